"""Controllers: gain spaces, presets (docs/model.md, "Controllers") and their laws (:mod:`.laws`).

Units of the ABC gains are those of the default unit-consistent design (errors z1 [N],
z2 [N/s], z3 [N/s²]); the printed design (``scaling: paper``) measures its errors in N,
m/s and Pa, so the same names carry other units there (docs/model.md).
"""

from __future__ import annotations

from collections.abc import Mapping

from .gains import ControllerSpec, GainError, GainSpec, OptionSpec

PI = ControllerSpec(
    name="pi", kind=0, title="PI (paper §IV.i)",
    gains=(
        GainSpec("kp", "V/N", 1e-7, 1e-2, description="proportional gain on the force error e = F_r − F",
                 zero="no proportional action"),
        GainSpec("ki", "V/N per sample", 1e-9, 1e-2,
                 description="gain on the per-sample error sum Σe (ki/T_s is the integral gain in V/(N·s))",
                 zero="no integral action"),
    ),
    presets={"paper": {"kp": 0.0008, "ki": 0.025}},
)

_ADAPT_OLD = ("adaptation gain",)

ABC = ControllerSpec(
    name="abc", kind=1, title="adaptive backstepping (paper §III.A)",
    gains=(
        GainSpec("k1", "1/s", 1.0, 1e4, description="decay rate of the force error z1 = F − F_r",
                 zero="z1 is damped only through its coupling to z2"),
        GainSpec("k2", "1/s", 1.0, 1e4, description="decay rate of the velocity-level error z2 [N/s]",
                 zero="z2 is damped only through its couplings"),
        GainSpec("k3", "1/s", 1.0, 1e4, description="decay rate of the pressure-level error z3 [N/s²]",
                 zero="z3 is damped only through its coupling to z2"),
        GainSpec("gamma2", "1/N^2", 1e-30, 1e-10, legacy_units=_ADAPT_OLD,
                 description="adaptation rate of θ̂2 (estimate of B_p/m_p)",
                 zero="θ̂2 stays at its nominal value (adaptation off)"),
        GainSpec("gamma4", "s^4/m^6", 1e-12, 1e2, legacy_units=_ADAPT_OLD,
                 description="adaptation rate of θ̂4 (estimate of 4β_e A_p/V_t)",
                 zero="θ̂4 stays at its nominal value (adaptation off)"),
        GainSpec("gamma5", "s^2/N^2", 1e-36, 1e-16, legacy_units=_ADAPT_OLD,
                 description="adaptation rate of θ̂5 (estimate of 4β_e C_ip/V_t)",
                 zero="θ̂5 stays at its nominal value (adaptation off)"),
        GainSpec("F1", "N/s^5", 1e-2, 1e6, legacy_units=("robust gain (z1-rate unit)",),
                 description="robust term on |z1| (eq. 25, regularised with δ = 1 N/s²)",
                 zero="no robust term on z1"),
        GainSpec("F2", "N/s^4", 1e-2, 1e8, legacy_units=("robust gain (z2-rate unit)",),
                 description="robust term on |z2| (eq. 25, regularised with δ = 1 N/s²)",
                 zero="no robust term on z2"),
        GainSpec("F3", "N/s^3", 1e-2, 1e10, legacy_units=("robust gain (z3-rate unit)",),
                 description="switching amplitude F3·sgn z3 acting on ż3",
                 zero="no switching term (no chattering from sgn z3)"),
    ),
    options=(OptionSpec("scaling", {"scaled": 0.0, "paper": 1.0}, "scaled",
                        "error scaling: unit-consistent (default) or as printed"),),
    presets={"paper": {"k1": 150.0, "k2": 2.5e8, "k3": 2.5e5, "gamma2": 2.5e-11, "gamma4": 4e4,
                       "gamma5": 5e-12, "F1": 150.0, "F2": 350.0, "F3": 200.0}},
    preset_options={"paper": {"scaling": "paper"}},
    numeric_options={"delta": 1.0},
)


def rasmc_kappa_squared(gains: Mapping[str, float], nominal=None) -> dict[str, float]:
    """κi² of the RASMC adaptation channels (σ' = … + Σ κi Υi) for the nominal plant:
    κ1 = a0 − k_f θ3 [1/s²], κ2 = k_f (a1 − θ2) [N/(m·s)], κ3 = k_f θ1 [m²/s²].

    ε_i·κ_i² [1/s²] is the normalised rate ``eps<i>_n``: with the law's cancellation the
    linear part of the adaptive loop is σ̈ + h σ̇ + (Σ ε_i κ_i²) σ = 0.
    """
    from ..model.parameters import PAPER_PARAMETERS
    from .laws import rasmc_surface

    p = PAPER_PARAMETERS if nominal is None else nominal
    th1, th2, th3, th4, th5, th6 = p.theta
    _, _, _, k1, k2, k3 = rasmc_surface.py_func(
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, float(gains["c1"]), float(gains["c2"]),
        float(gains["k1_bar"]), float(gains["k2_bar"]), p.sensor_stiffness_N_per_m, th1, th2, th3, th4, th5, th6)
    return {"eps1": k1 * k1, "eps2": k2 * k2, "eps3": k3 * k3}


def _eps_n(i: int, what: str) -> GainSpec:
    return GainSpec(f"eps{i}_n", "1/s^2", 1e-4, 1e6, normalises=f"eps{i}",
                    description=f"normalised adaptation rate of Υ̂{i} ({what}): eps{i}·κ{i}², the squared "
                                f"natural frequency its adaptive loop adds (1 = 1 rad/s); docs/model.md",
                    zero=f"Υ̂{i} stays 0 (adaptation off)")


RASMC = ControllerSpec(
    name="rasmc", kind=2, title="robust adaptive sliding mode (paper §III.B)",
    gains=(
        GainSpec("h", "1/s", 1.0, 1e4, description="reaching-law rate: σ' = −h (σ + β sgn σ)",
                 zero="no reaching action (σ is not driven to 0)"),
        GainSpec("beta", "N/s^2", 1e-2, 1e7, description="switching amplitude of the reaching law (σ units)",
                 zero="linear reaching law, no switching term"),
        GainSpec("c1", "1/s", 1.0, 1e5, description="first surface corner: ē2 = ē1' + c1 ē1",
                 zero="ē2 = ē1' (no force-error term)"),
        GainSpec("c2", "1/s", 1.0, 1e5, description="second surface corner: ē3 = ē2' + c2 ē2",
                 zero="ē3 = ē2'"),
        GainSpec("k1_bar", "1/s^2", 1.0, 1e8, description="weight of ē1 in σ = k̄1 ē1 + k̄2 ē2 + ē3",
                 zero="σ has no direct ē1 term"),
        GainSpec("k2_bar", "1/s", 1.0, 1e5, description="weight of ē2 in σ = k̄1 ē1 + k̄2 ē2 + ē3",
                 zero="σ has no ē2 term"),
        GainSpec("eps1", "s^2", 1e-24, 1e-8, legacy_units=_ADAPT_OLD,
                 description="adaptation rate of Υ̂1 (force-rate uncertainty, N/s): Υ̂1' = ε1 κ1 σ",
                 zero="Υ̂1 stays 0 (adaptation off)"),
        GainSpec("eps2", "m^2/N^2", 1e-30, 1e-14, legacy_units=_ADAPT_OLD,
                 description="adaptation rate of Υ̂2 (acceleration uncertainty, m/s²): Υ̂2' = ε2 κ2 σ",
                 zero="Υ̂2 stays 0 (adaptation off)"),
        GainSpec("eps3", "s^2/m^4", 1e-10, 1e4, legacy_units=_ADAPT_OLD,
                 description="adaptation rate of Υ̂3 (pressure-rate uncertainty, Pa/s): Υ̂3' = ε3 κ3 σ",
                 zero="Υ̂3 stays 0 (adaptation off)"),
        GainSpec("phi", "N/s^2", 1e-2, 1e7, optional_default=0.0,
                 description="boundary layer: sgn σ replaced by sat(σ/φ)", zero="pure sgn σ (default)"),
    ),
    presets={"paper": {"h": 450.0, "beta": 500.0, "c1": 8000.0, "c2": 10000.0, "k1_bar": 1000.0,
                       "k2_bar": 1500.0, "eps1": 500.0, "eps2": 300.0, "eps3": 700.0}},
    normalised=(_eps_n(1, "force rate"), _eps_n(2, "acceleration"), _eps_n(3, "pressure rate")),
    normal_scales=rasmc_kappa_squared,
)

CONTROLLERS: dict[str, ControllerSpec] = {c.name: c for c in (PI, ABC, RASMC)}


def get_controller(name: str) -> ControllerSpec:
    """The controller spec by name, or a :class:`GainError` listing the allowed names."""
    try:
        return CONTROLLERS[name]
    except KeyError:
        raise GainError(f"unknown controller {name!r}; allowed: {', '.join(CONTROLLERS)}") from None


__all__ = ["CONTROLLERS", "ControllerSpec", "GainError", "GainSpec", "OptionSpec", "get_controller",
           "rasmc_kappa_squared"]
