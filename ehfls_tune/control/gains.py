"""Gain spaces and presets of the three controllers (docs/model.md, "Controllers").

A :class:`ControllerSpec` names a controller's gains (order = the engine's gain
vector), their units, meanings, default search bounds and log flags, its options and
presets.  A gain may also be offered in a *normalised* form (:attr:`GainSpec.normalises`):
a second name whose value is the raw gain times a scale that depends on the other gains
and the nominal plant (RASMC's ``eps1_n`` = ε1·κ1², see docs/model.md).  The engine, the
certificates and the gain file always see the raw gains.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import BadInput

__all__ = [
    "ADAPTATION_LEGACY_UNITS",
    "GainError",
    "GainSpec",
    "OptionSpec",
    "ControllerSpec",
    "check_gain_value",
]

#: the unit earlier toolkit versions wrote for every adaptation rate (still accepted)
ADAPTATION_LEGACY_UNITS = ("adaptation gain",)


class GainError(BadInput):
    """A gain set that cannot be simulated (unknown, missing, non-finite, negative)."""


@dataclass(frozen=True)
class GainSpec:
    """One tunable gain: name, unit, default search bounds [low, high], log scale."""

    name: str
    unit: str
    low: float
    high: float
    log: bool = True
    optional_default: float | None = None  # value used when an optional gain is absent
    description: str = ""
    #: what a value of 0 does (every gain is >= 0)
    zero: str = ""
    #: for a normalised form: the raw gain it stands for (value = raw × scale)
    normalises: str | None = None
    #: units written by earlier toolkit versions, still accepted when loading a gain file
    legacy_units: tuple[str, ...] = ()


@dataclass(frozen=True)
class OptionSpec:
    """A controller option (a structural choice, not tuned): allowed values by name."""

    name: str
    choices: Mapping[str, float]
    default: str
    description: str = ""


@dataclass(frozen=True)
class ControllerSpec:
    """A controller's name, gain space, options and presets (the law and its treatment:
    :class:`~ehfls_tune.control.controller.Controller`)."""

    name: str
    title: str
    gains: tuple[GainSpec, ...]
    options: tuple[OptionSpec, ...] = ()
    presets: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    preset_options: Mapping[str, Mapping[str, str]] = field(default_factory=dict)
    #: extra numeric options appended to the engine gain vector (name → default)
    numeric_options: Mapping[str, float] = field(default_factory=dict)
    #: normalised forms of some gains (GainSpec with ``normalises`` set)
    normalised: tuple[GainSpec, ...] = ()
    #: (complete raw gains, nominal plant or None = paper) → {raw name: scale}, value_n = raw × scale
    normal_scales: Callable[[Mapping[str, float], object], Mapping[str, float]] | None = None

    @property
    def gain_names(self) -> tuple[str, ...]:
        return tuple(g.name for g in self.gains)

    def gain(self, name: str) -> GainSpec:
        """A gain (raw or normalised form) by name."""
        for g in self.gains + self.normalised:
            if g.name == name:
                return g
        allowed = ", ".join(self.gain_names + tuple(g.name for g in self.normalised))
        raise GainError(f"unknown gain {name!r} for controller {self.name!r}; allowed: {allowed}")

    def missing(self, names) -> list[str]:
        """Required raw gains given neither directly nor by their normalised form; a gain
        given in both forms is an error."""
        names = set(names)
        for g in self.normalised:
            if g.name in names and g.normalises in names:
                raise GainError(
                    f"gain {g.normalises} given twice for controller {self.name!r}: "
                    f"as {g.normalises} and as its normalised form {g.name}; give one"
                )
        covered = names | {g.normalises for g in self.normalised if g.name in names}
        return [g.name for g in self.gains if g.name not in covered and g.optional_default is None]

    def merge(self, base: Mapping[str, float], overrides: Mapping[str, float]) -> dict[str, float]:
        """``base`` updated by ``overrides``; an override in one form (eps1 or eps1_n)
        replaces the base value given in the other form."""
        out = dict(base)
        for name in overrides:
            g = self.gain(name)
            other = g.normalises or next((n.name for n in self.normalised if n.normalises == name), None)
            out.pop(other, None)
        out.update(overrides)
        return out

    def normalised_values(self, gains: Mapping[str, float], nominal=None) -> dict[str, float]:
        """The normalised forms of a complete raw gain set (empty if the controller has none)."""
        if not self.normalised or self.normal_scales is None:
            return {}
        scales = self.normal_scales(gains, nominal)
        return {g.name: float(gains[g.normalises]) * float(scales[g.normalises]) for g in self.normalised}

    def _denormalise(self, values: dict[str, float], norm: dict[str, float], nominal) -> None:
        """Raw values (in place) for gains given in normalised form."""
        if not norm:
            return
        for name, value in norm.items():
            check_gain_value(self.name, name, value)
        scales = self.normal_scales(values, nominal)  # type: ignore[misc]
        for name, value in norm.items():
            raw = self.gain(name).normalises
            scale = float(scales[raw])
            if float(value) == 0.0:
                values[raw] = 0.0
            elif not (math.isfinite(scale) and scale > 0):
                raise GainError(
                    f"gain {name}={value!r} for controller {self.name!r} cannot be realised: its "
                    f"scale is {scale:g} at these gains; give {raw} directly"
                )
            else:
                values[raw] = float(value) / scale

    def resolve(
        self, preset: str | None = None, overrides: Mapping[str, float] | None = None, nominal=None
    ) -> dict[str, float]:
        """Raw gains from a preset plus overrides (raw or normalised names), validated;
        missing gains are an error.  ``nominal``: the plant of the normalisation (None = paper)."""
        values: dict[str, float] = {}
        norm: dict[str, float] = {}
        if preset is not None:
            if preset not in self.presets:
                raise GainError(
                    f"unknown preset {preset!r} for controller {self.name!r}; "
                    f"allowed: {', '.join(self.presets) or '(none)'}"
                )
            values.update(self.presets[preset])
        overrides = dict(overrides or {})
        self.missing(overrides)  # a gain given in both forms is an error
        for name, value in overrides.items():
            g = self.gain(name)
            if g.normalises is not None:
                norm[name] = value
                values.pop(g.normalises, None)
            else:
                values[name] = value
        covered = {self.gain(n).normalises for n in norm}
        for g in self.gains:
            if g.name not in values and g.name not in covered:
                if g.optional_default is not None:
                    values[g.name] = g.optional_default
                else:
                    raise GainError(
                        f"missing gain {g.name!r} for controller {self.name!r} "
                        f"(give a value for {g.name} or a preset); "
                        f"search range {g.low:g}..{g.high:g} {g.unit}"
                    )
        for name, value in values.items():
            check_gain_value(self.name, name, value)
        self._denormalise(values, norm, nominal)
        return {g.name: float(values[g.name]) for g in self.gains}

    def resolve_options(
        self, preset: str | None = None, overrides: Mapping[str, str] | None = None
    ) -> dict[str, str]:
        """Controller options: defaults, then the preset's, then overrides (validated)."""
        out = {o.name: o.default for o in self.options}
        if preset is not None:
            out.update(self.preset_options.get(preset, {}))
        for name, value in (overrides or {}).items():
            spec = next((o for o in self.options if o.name == name), None)
            if spec is None:
                allowed = ", ".join(o.name for o in self.options) or "(none)"
                raise GainError(f"unknown option {name!r} for controller {self.name!r}; allowed: {allowed}")
            if str(value) not in spec.choices:
                raise GainError(
                    f"option {name}={value!r} for controller {self.name!r}; "
                    f"allowed: {', '.join(spec.choices)}"
                )
            out[name] = str(value)
        return out

    def vector(self, gains: Mapping[str, float], options: Mapping[str, str] | None = None) -> np.ndarray:
        """Engine gain vector: gains in declared order, then numeric option codes."""
        opts = self.resolve_options(None, options)
        g = [float(gains[n]) for n in self.gain_names]
        g += [float(spec.choices[opts[spec.name]]) for spec in self.options]
        g += list(self.numeric_options.values())
        return np.asarray(g, dtype=float)

    def matrix(
        self, gain_sets: Sequence[Mapping[str, float]] | np.ndarray, options: Mapping[str, str] | None = None
    ) -> np.ndarray:
        """(n, n_engine) gain matrix from dicts or from an (n, n_gains) array."""
        if isinstance(gain_sets, np.ndarray):
            arr = np.atleast_2d(np.asarray(gain_sets, dtype=float))
            n_req = len(self.gains)
            while n_req and self.gains[n_req - 1].optional_default is not None:
                n_req -= 1  # trailing optional gains may be left out, as in a dict
            if not n_req <= arr.shape[1] <= len(self.gains):
                allowed = f"{n_req}..{len(self.gains)}" if n_req < len(self.gains) else f"{n_req}"
                raise GainError(
                    f"gain array has {arr.shape[1]} columns; {self.name} takes {allowed} "
                    f"({', '.join(self.gain_names)}, in this order)"
                )
            if arr.shape[1] < len(self.gains):
                fill = [g.optional_default for g in self.gains[arr.shape[1] :]]
                arr = np.hstack([arr, np.broadcast_to(np.asarray(fill, float), (arr.shape[0], len(fill)))])
            tail = self.vector(dict(zip(self.gain_names, arr[0])), options)[len(self.gains) :]
            return np.hstack([arr, np.broadcast_to(tail, (arr.shape[0], tail.size))])
        return np.vstack([self.vector(g, options) for g in gain_sets])


def check_gain_value(controller: str, name: str, value: object) -> None:
    """Raise :class:`GainError` unless value is a finite number ≥ 0."""
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise GainError(
            f"gain {name}={value!r} for controller {controller!r} is not a number; "
            "allowed: finite values >= 0"
        ) from None
    if not math.isfinite(v) or v < 0:
        raise GainError(
            f"gain {name}={value!r} for controller {controller!r} is out of domain; "
            "allowed: finite values >= 0"
        )
