"""Gain spaces and presets of the three controllers (MODEL.md §5 table).

A :class:`ControllerSpec` names a controller's gains (order = the engine's gain
vector), their units, default search bounds and log flags, its options and presets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np


class GainError(ValueError):
    """A gain set that cannot be simulated (unknown, missing, non-finite, negative)."""


@dataclass(frozen=True)
class GainSpec:
    """One tunable gain: name, unit, default search bounds [low, high], log scale."""

    name: str
    unit: str
    low: float
    high: float
    log: bool = True
    optional_default: float | None = None   # value used when an optional gain is absent
    description: str = ""


@dataclass(frozen=True)
class OptionSpec:
    """A controller option (a structural choice, not tuned): allowed values by name."""

    name: str
    choices: Mapping[str, float]
    default: str
    description: str = ""


@dataclass(frozen=True)
class ControllerSpec:
    """A controller's name, engine kind, gain space, options and presets."""

    name: str
    kind: int
    title: str
    gains: tuple[GainSpec, ...]
    options: tuple[OptionSpec, ...] = ()
    presets: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    preset_options: Mapping[str, Mapping[str, str]] = field(default_factory=dict)
    #: extra numeric options appended to the engine gain vector (name → default)
    numeric_options: Mapping[str, float] = field(default_factory=dict)

    @property
    def gain_names(self) -> tuple[str, ...]:
        return tuple(g.name for g in self.gains)

    def gain(self, name: str) -> GainSpec:
        for g in self.gains:
            if g.name == name:
                return g
        raise GainError(f"unknown gain {name!r} for controller {self.name!r}; "
                        f"allowed: {', '.join(self.gain_names)}")

    def resolve(self, preset: str | None = None, overrides: Mapping[str, float] | None = None
                ) -> dict[str, float]:
        """Gains from a preset plus overrides, validated; missing gains are an error."""
        values: dict[str, float] = {}
        if preset is not None:
            if preset not in self.presets:
                raise GainError(f"unknown preset {preset!r} for controller {self.name!r}; "
                                f"allowed: {', '.join(self.presets) or '(none)'}")
            values.update(self.presets[preset])
        for name, value in (overrides or {}).items():
            self.gain(name)
            values[name] = value
        for g in self.gains:
            if g.name not in values:
                if g.optional_default is not None:
                    values[g.name] = g.optional_default
                else:
                    raise GainError(f"missing gain {g.name!r} for controller {self.name!r} "
                                    f"(give --gain {g.name}=VALUE or a preset); "
                                    f"search range {g.low:g}..{g.high:g} {g.unit}")
        for name, value in values.items():
            check_gain_value(self.name, name, value)
        return {g.name: float(values[g.name]) for g in self.gains}

    def resolve_options(self, preset: str | None = None,
                        overrides: Mapping[str, str] | None = None) -> dict[str, str]:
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
                raise GainError(f"option {name}={value!r} for controller {self.name!r}; "
                                f"allowed: {', '.join(spec.choices)}")
            out[name] = str(value)
        return out

    def vector(self, gains: Mapping[str, float], options: Mapping[str, str] | None = None) -> np.ndarray:
        """Engine gain vector: gains in declared order, then numeric option codes."""
        opts = self.resolve_options(None, options)
        g = [float(gains[n]) for n in self.gain_names]
        g += [float(spec.choices[opts[spec.name]]) for spec in self.options]
        g += list(self.numeric_options.values())
        return np.asarray(g, dtype=float)

    def matrix(self, gain_sets: "list[Mapping[str, float]] | np.ndarray",
               options: Mapping[str, str] | None = None) -> np.ndarray:
        """(n, n_engine) gain matrix from dicts or from an (n, n_gains) array."""
        if isinstance(gain_sets, np.ndarray):
            arr = np.atleast_2d(np.asarray(gain_sets, dtype=float))
            if arr.shape[1] != len(self.gains):
                raise GainError(f"gain array has {arr.shape[1]} columns; {self.name} has "
                                f"{len(self.gains)} gains ({', '.join(self.gain_names)})")
            tail = self.vector(dict(zip(self.gain_names, arr[0])), options)[len(self.gains):]
            return np.hstack([arr, np.broadcast_to(tail, (arr.shape[0], tail.size))])
        return np.vstack([self.vector(g, options) for g in gain_sets])


def check_gain_value(controller: str, name: str, value: object) -> None:
    """Raise :class:`GainError` unless value is a finite number ≥ 0."""
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise GainError(f"gain {name}={value!r} for controller {controller!r} is not a number; "
                        "allowed: finite values >= 0") from None
    if not math.isfinite(v) or v < 0:
        raise GainError(f"gain {name}={value!r} for controller {controller!r} is out of domain; "
                        "allowed: finite values >= 0")
