"""Controllers: gain spaces, presets (MODEL.md §5) and their laws (:mod:`.laws`)."""

from __future__ import annotations

from .gains import ControllerSpec, GainError, GainSpec, OptionSpec

PI = ControllerSpec(
    name="pi", kind=0, title="PI (paper §IV.i)",
    gains=(
        GainSpec("kp", "V/N", 1e-7, 1e-2, description="proportional gain"),
        GainSpec("ki", "V/N per sample", 1e-9, 1e-2, description="per-sample integral gain"),
    ),
    presets={"paper": {"kp": 0.0008, "ki": 0.025}},
)

ABC = ControllerSpec(
    name="abc", kind=1, title="adaptive backstepping (paper §III.A)",
    gains=(
        GainSpec("k1", "1/s", 1.0, 1e4),
        GainSpec("k2", "1/s", 1.0, 1e4),
        GainSpec("k3", "1/s", 1.0, 1e4),
        GainSpec("gamma2", "adaptation gain", 1e-30, 1e-10),
        GainSpec("gamma4", "adaptation gain", 1e-12, 1e2),
        GainSpec("gamma5", "adaptation gain", 1e-36, 1e-16),
        GainSpec("F1", "robust gain (z1-rate unit)", 1e-2, 1e6),
        GainSpec("F2", "robust gain (z2-rate unit)", 1e-2, 1e8),
        GainSpec("F3", "robust gain (z3-rate unit)", 1e-2, 1e10),
    ),
    options=(OptionSpec("scaling", {"scaled": 0.0, "paper": 1.0}, "scaled",
                        "error scaling: unit-consistent (default) or as printed"),),
    presets={"paper": {"k1": 150.0, "k2": 2.5e8, "k3": 2.5e5, "gamma2": 2.5e-11, "gamma4": 4e4,
                       "gamma5": 5e-12, "F1": 150.0, "F2": 350.0, "F3": 200.0}},
    preset_options={"paper": {"scaling": "paper"}},
    numeric_options={"delta": 1.0},
)

RASMC = ControllerSpec(
    name="rasmc", kind=2, title="robust adaptive sliding mode (paper §III.B)",
    gains=(
        GainSpec("h", "1/s", 1.0, 1e4, description="reaching-law gain"),
        GainSpec("beta", "N/s^2", 1e-2, 1e7, description="switching amplitude"),
        GainSpec("c1", "1/s", 1.0, 1e5),
        GainSpec("c2", "1/s", 1.0, 1e5),
        GainSpec("k1_bar", "1/s^2", 1.0, 1e8),
        GainSpec("k2_bar", "1/s", 1.0, 1e5),
        GainSpec("eps1", "adaptation gain", 1e-24, 1e-8),
        GainSpec("eps2", "adaptation gain", 1e-30, 1e-14),
        GainSpec("eps3", "adaptation gain", 1e-10, 1e4),
        GainSpec("phi", "N/s^2", 1e-2, 1e7, optional_default=0.0,
                 description="boundary layer (0 = pure sgn)"),
    ),
    presets={"paper": {"h": 450.0, "beta": 500.0, "c1": 8000.0, "c2": 10000.0, "k1_bar": 1000.0,
                       "k2_bar": 1500.0, "eps1": 500.0, "eps2": 300.0, "eps3": 700.0}},
)

CONTROLLERS: dict[str, ControllerSpec] = {c.name: c for c in (PI, ABC, RASMC)}


def get_controller(name: str) -> ControllerSpec:
    """The controller spec by name, or a :class:`GainError` listing the allowed names."""
    try:
        return CONTROLLERS[name]
    except KeyError:
        raise GainError(f"unknown controller {name!r}; allowed: {', '.join(CONTROLLERS)}") from None


__all__ = ["CONTROLLERS", "ControllerSpec", "GainError", "GainSpec", "OptionSpec", "get_controller"]
