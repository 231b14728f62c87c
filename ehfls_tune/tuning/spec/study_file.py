"""Study files (``studies/*.yaml``): validated on load, hashed for resume identity.

Every error names the file, the key and the allowed values or range; see
``docs/study-files.md`` for the format.
"""

from __future__ import annotations

import hashlib
import json
import math
import typing
from pathlib import Path
from typing import Literal

from pydantic import ConfigDict, Field, PrivateAttr, ValidationError, field_validator, model_validator

from ...control import CONTROLLERS, get_controller
from ...errors import BadInput
from ...model.scenarios import Scenario, default_delay_samples
from ..search_registry import SEARCHES
from .checks import StrictModel as _Strict
from .labels import FREQUENCY_METRICS
from .labels import METRICS as METRIC_TABLE
from .scenario import ScenarioSpec

__all__ = [
    "METRICS",
    "AGGREGATES",
    "SAMPLERS",
    "OPTIMIZER_TYPES",
    "DEFAULT_SAMPLERS",
    "CONSTRAINTS",
    "MARGIN_CONSTRAINTS",
    "MARGIN_MODES",
    "FREQUENCY",
    "StudyError",
    "GainRange",
    "ObjectiveSpec",
    "ConstraintSpec",
    "LOCAL_METHODS",
    "sampler_names",
    "OptimizerSpec",
    "StudySpec",
    "ControllerEntry",
    "ComparisonSpec",
    "check_from_plant_ranges",
    "load_study_plant",
    "load_study",
    "load_study_file",
]

METRICS = tuple(METRIC_TABLE)
AGGREGATES = ("mean", "worst", "cvar")
#: the built-in searches a study file names with ``optimizer.sampler`` (tuning/search/searches.py; what
#: each can do is its registered ``Search``); a search registered at runtime adds its name
SAMPLERS = ("ipop-cmaes", "tpe", "motpe", "cmaes", "nsga2", "optuna-nsga2", "random")
#: ``optimizer.type`` values; ``scipy-de`` names a search of its own (the sampler is not used)
OPTIMIZER_TYPES = ("optuna", "hybrid", "scipy-de")
#: what a study file that names no sampler gets: single objective, several objectives
DEFAULT_SAMPLERS = ("ipop-cmaes", "nsga2")
CONSTRAINTS: tuple[str, ...] = (
    "q_margin",
    "sampled_data",
    "gain_margin",
    "phase_margin",
    "delay_margin",
    "saturation_fraction",
    "peak_error",
    "rmse",
    "chattering_energy",
)
#: the constraints that the default margin requirements fill in (docs/model.md §5)
MARGIN_CONSTRAINTS = ("gain_margin", "phase_margin", "delay_margin", "sampled_data")
#: what a study's ``margins`` key allows: the default margin requirements, or none
MARGIN_MODES = ("default", "none")
#: frequency-response metrics (nominal plant; maximised objectives, ``min`` constraints)
FREQUENCY = tuple(FREQUENCY_METRICS)
CONSTRAINTS += FREQUENCY


class StudyError(BadInput):
    """A study file that cannot be used (one line: file, key, allowed)."""


class GainRange(_Strict):
    """Search range of one tuned gain (defaults: the controller's gain space)."""

    low: float | None = Field(None, gt=0)
    high: float | None = Field(None, gt=0)
    log: bool | None = None


class ObjectiveSpec(_Strict):
    """An objective: a metric aggregated over scenarios and plants (minimised), or a
    frequency-response metric of the nominal loop (``bandwidth_Hz``, ``double_ten_Hz``:
    maximised, i.e. its negative minimised; no aggregate)."""

    metric: Literal[METRICS + FREQUENCY]  # type: ignore[valid-type]
    aggregate: Literal[AGGREGATES] = "mean"  # type: ignore[valid-type]
    alpha: float = Field(0.9, gt=0, lt=1, description="CVaR level: mean of the worst (1-alpha) share")

    @model_validator(mode="after")
    def _frequency(self):
        given = {"aggregate", "alpha"} & self.model_fields_set
        if self.metric in FREQUENCY and given:
            raise ValueError(
                f"objective {self.metric} is computed once at the nominal plant; "
                f"it takes no {' or '.join(sorted(given))}"
            )
        return self

    @property
    def label(self) -> str:
        if self.metric in FREQUENCY:
            return f"neg_{self.metric}"
        return f"{self.metric}_{self.aggregate}" + (f"{self.alpha:g}" if self.aggregate == "cvar" else "")


class ConstraintSpec(_Strict):
    """A constraint, reported as g ≤ 0 feasible.

    ``q_margin``: λ_min(Q) ≥ min (RASMC); ``sampled_data``: the sampled-data certificate
    (spectral radius < 1, or ≤ ``max_radius``); ``gain_margin`` ≥ ``min_dB``,
    ``phase_margin`` ≥ ``min_deg``, ``delay_margin`` ≥ ``min_samples`` (docs/model.md §5;
    an omitted bound is the default requirement); metric constraints: the metric's worst
    case over scenarios ≤ max.
    """

    type: Literal[CONSTRAINTS]  # type: ignore[valid-type]
    min: float | None = None
    max: float | None = None
    min_dB: float | None = None
    min_deg: float | None = None
    min_samples: float | None = None
    max_radius: float | None = None

    @model_validator(mode="after")
    def _bounds(self):
        if self.type == "q_margin" and self.min is None:
            object.__setattr__(self, "min", 0.0)
        if self.type in METRICS and self.max is None:
            raise ValueError(f"constraint {self.type} needs 'max'")
        if self.type in FREQUENCY and self.min is None:
            raise ValueError(f"constraint {self.type} needs 'min' [Hz]")
        from .checks import check_constraint_bounds

        check_constraint_bounds(self)
        return self


LOCAL_METHODS = ("ipopt", "nelder-mead", "powell")


def sampler_names() -> tuple[str, ...]:
    """What ``optimizer.sampler`` may name: the built-in searches, then every search
    registered at runtime (tuning/search_registry.py) but those named by ``optimizer.type``."""
    extra = tuple(n for n in SEARCHES if n not in SAMPLERS and n not in OPTIMIZER_TYPES)
    return SAMPLERS + extra


class OptimizerSpec(_Strict):
    """How to search: Optuna batches (``type: optuna``), Optuna then local refinement of
    the best trials (``type: hybrid``, ``global`` = the sampler, ``local`` = ipopt |
    nelder-mead | powell), or SciPy's vectorised differential evolution (``type: scipy-de``,
    optionally followed by ``local``)."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    type: Literal[OPTIMIZER_TYPES] = "optuna"  # type: ignore[valid-type]
    sampler: str | None = None  # sampler_names(); None: DEFAULT_SAMPLERS
    global_sampler: str | None = Field(None, alias="global")
    local: Literal[LOCAL_METHODS] | None = None  # type: ignore[valid-type]
    n_local: int = Field(1, ge=1, le=100, description="best feasible trials refined locally")
    local_iterations: int = Field(60, ge=1, le=10_000)
    smoothing: dict[str, float] = Field(
        default_factory=dict, description="surrogate widths per call site (gradient path)"
    )
    n_trials: int = Field(100, ge=1, le=1_000_000)
    batch_size: int = Field(32, ge=1, le=65_536)
    seed: int = Field(0, ge=0, le=2**32 - 1)
    penalty: float = Field(1e3, ge=0, description="CMA-ES: objective += penalty × Σ max(g, 0)")
    n_startup_trials: int | None = Field(None, ge=0)
    warm_start: str | None = Field(
        None,
        min_length=1,
        max_length=1000,
        description="ipop-cmaes: a gain file, or a results folder (its best.yaml), relative to the "
        "study file; its gains are the first run's mean and first candidate",
    )

    @field_validator("sampler", "global_sampler", mode="before")
    @classmethod
    def _registered_sampler(cls, value):
        names = sampler_names()
        if value is not None and not any(value == n and type(value) is str for n in names):
            allowed = ", ".join(map(repr, names[:-1])) + f" or {names[-1]!r}"
            raise ValueError(f"got {value!r}; allowed: {allowed}")
        return value

    @model_validator(mode="after")
    def _global(self):
        if self.global_sampler is not None:
            object.__setattr__(self, "sampler", self.global_sampler)
        if self.type == "hybrid" and self.local is None:
            raise ValueError("type hybrid needs 'local' (ipopt, nelder-mead or powell)")
        for k, w in self.smoothing.items():
            if not (math.isfinite(w) and w > 0):
                raise ValueError(f"smoothing.{k}={w}; allowed: finite widths > 0")
        return self


def _registered_controller(name: str) -> str:
    """``name`` if it is a registered controller, else the error listing the allowed names."""
    if name not in CONTROLLERS:
        raise ValueError(f"got {name!r}; allowed: {', '.join(CONTROLLERS)} (registered controllers)")
    return name


class StudySpec(_Strict):
    """A tuning study (see docs/study-files.md)."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    controller: str
    options: dict[str, str] = {}
    tune: dict[str, GainRange | None]
    fixed: dict[str, float] = {}
    scenarios: list[ScenarioSpec] = Field(min_length=1)
    duration_s: float = Field(2.0, ge=0.01, le=3600)
    n_sub: int = Field(10, ge=1, le=1000)
    objectives: list[ObjectiveSpec] = Field(min_length=1, max_length=4)
    constraints: list[ConstraintSpec] = []
    margins: Literal[MARGIN_MODES] = Field(  # type: ignore[valid-type]
        "default", description="default: the default margin requirements fill in; none: only those named"
    )
    optimizer: OptimizerSpec = OptimizerSpec()
    storage: str | None = None
    plant: str | None = Field(None, description="plant file (calibrate --plant-out): the nominal model")

    @field_validator("controller")
    @classmethod
    def _registered(cls, v: str) -> str:
        return _registered_controller(v)

    @field_validator("tune", mode="before")
    @classmethod
    def _list_to_map(cls, v):
        if isinstance(v, list):
            if not all(isinstance(name, str) for name in v):
                raise ValueError("tune: expected a list of gain names or a mapping name → {low, high, log}")
            return dict.fromkeys(v)
        return v

    @model_validator(mode="after")
    def _gains(self):
        spec = get_controller(self.controller)
        spec.resolve_options(None, self.options)
        for name in list(self.tune) + list(self.fixed):
            spec.gain(name)
        both = set(self.tune) & set(self.fixed)
        if both:
            raise ValueError(f"gains both tuned and fixed: {', '.join(sorted(both))}")
        if not self.tune:
            raise ValueError("tune: at least one gain to tune")
        missing = spec.missing(set(self.tune) | set(self.fixed))  # raw or normalised (eps1_n) names
        if missing:
            raise ValueError(
                f"gains neither tuned nor fixed: {', '.join(missing)} (add them to tune or fixed)"
            )
        for name, value in self.fixed.items():
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"fixed.{name}={value}; allowed: finite values >= 0")
        for name in self.tune:
            lo, hi, _ = self.bounds(name)
            if not lo < hi:
                raise ValueError(f"tune.{name}: low={lo:g} must be < high={hi:g}")
        if self.optimizer.local == "ipopt" and any(spec.gain(n).normalises for n in self.tune):
            raise ValueError(
                "optimizer.local ipopt differentiates raw gains; tune eps1..eps3 "
                "instead of their normalised forms, or use nelder-mead / powell"
            )
        if self.optimizer.sampler is None:
            object.__setattr__(self.optimizer, "sampler", DEFAULT_SAMPLERS[len(self.objectives) > 1])
        if self.optimizer.warm_start is not None and (
            self.optimizer.sampler != "ipop-cmaes" or self.optimizer.type != "optuna"
        ):
            raise ValueError(
                "optimizer.warm_start: only the default search (sampler ipop-cmaes, type optuna) "
                f"takes a warm start; this study runs {self.optimizer.type} {self.optimizer.sampler}"
            )
        if self.optimizer.sampler in ("cmaes", "ipop-cmaes") and len(self.objectives) > 1:
            raise ValueError(
                f"optimizer.sampler {self.optimizer.sampler} is single-objective; use nsga2 or motpe"
            )
        extra = SEARCHES.get(self.optimizer.sampler) if self.optimizer.sampler not in SAMPLERS else None
        if extra is not None and not extra.multi_objective and len(self.objectives) > 1:
            raise ValueError(
                f"optimizer.sampler {self.optimizer.sampler} is single-objective; use nsga2 or motpe"
            )
        if len(self.objectives) > 1 and (self.optimizer.type == "scipy-de" or self.optimizer.local):
            what = "type scipy-de" if self.optimizer.type == "scipy-de" else f"local {self.optimizer.local}"
            raise ValueError(
                f"optimizer.{what} minimises one objective; this study has {len(self.objectives)} "
                f"({', '.join(o.label for o in self.objectives)}): keep one and bound the others with "
                "constraints, or search the front with nsga2 or motpe"
            )
        if self.optimizer.sampler in ("motpe",) and len(self.objectives) < 2:
            raise ValueError("optimizer.sampler motpe needs at least two objectives")
        if any(c.type in ("q_margin",) for c in self.constraints) and not spec.has_q_margin:
            with_q = [n for n, c in CONTROLLERS.items() if c.has_q_margin]
            raise ValueError(f"constraint q_margin applies to controller {', '.join(with_q)} only")
        named = [c.type for c in self.constraints if c.type in MARGIN_CONSTRAINTS]
        twice = sorted({t for t in named if named.count(t) > 1})
        if twice:
            raise ValueError(f"constraints: {', '.join(twice)} given twice; allowed: each margin once")
        _check_from_plant(self)
        from .checks import check_names

        check_names(self)
        return self

    # -------------------------------------------------------------- helpers
    def bounds(self, name: str) -> tuple[float, float, bool]:
        g = get_controller(self.controller).gain(name)
        r = self.tune.get(name) or GainRange()
        return (
            r.low if r.low is not None else g.low,
            r.high if r.high is not None else g.high,
            r.log if r.log is not None else g.log,
        )

    def build_scenarios(self, base: Path) -> list[Scenario]:
        plant = self.plant_model(base)
        ranges = plant.uncertainty_ranges() if plant is not None else None
        return [s.build(self.duration_s, base, ranges) for s in self.scenarios]

    def plant_model(self, base: Path = Path(".")):
        """The study's plant file (LoadedPlant), or None for the paper's model."""
        return load_study_plant(self.plant, base)

    def nominal_plant(self, base: Path = Path(".")):
        """The nominal model: the plant file's, else docs/model.md §1."""
        from ...model.parameters import PAPER_PARAMETERS

        plant = self.plant_model(base)
        return plant.plant if plant is not None else PAPER_PARAMETERS

    _base_dir: Path | None = PrivateAttr(None)

    def with_base(self, base: str | Path) -> StudySpec:
        """This spec with the folder its relative file paths resolve under (for the hash)."""
        self._base_dir = Path(base)
        return self

    def problem_hash(self, base: str | Path | None = None) -> str:
        """Hash of everything that defines the problem (not the budget, storage or seed),
        including the sha256 of every recorded ``file`` signal's contents; a plant file
        enters by the sha256 of its contents, not its path."""
        from .checks import file_digests

        d = self.model_dump(mode="json")
        d.pop("description", None)
        d.pop("storage", None)
        if d.get("margins") == "default":  # the toolkit's defaults, like its law: not the file's
            d.pop("margins")
        for c in d.get("constraints", []):  # bounds a file does not give: as before they existed
            for key in ("min_dB", "min_deg", "min_samples", "max_radius"):
                if c.get(key) is None:
                    c.pop(key, None)
        plant = d.pop("plant", None)
        if plant is not None:
            where = Path(base) if base is not None else self._base_dir or Path(".")
            d["plant_sha256"] = load_study_plant(plant, where).sha256
        for sc in d["scenarios"]:
            if sc.get("uncertainty") and not sc["uncertainty"].get("from_plant"):
                sc["uncertainty"].pop("from_plant", None)
            if sc.get("delay_samples") in (None, default_delay_samples(sc["sensors"])):
                sc.pop("delay_samples", None)  # the sensors' default timing: the hash of before timing
        d["optimizer"] = {k: v for k, v in d["optimizer"].items() if k in ("sampler", "penalty")}
        digests = file_digests(self, Path(base) if base is not None else self._base_dir or Path("."))
        if digests:
            d["file_sha256"] = digests
        blob = json.dumps(d, sort_keys=True).encode()
        return hashlib.sha256(blob).hexdigest()[:16]


class ControllerEntry(_Strict):
    """One controller of a comparison study: what to tune and hold fixed."""

    options: dict[str, str] = {}
    tune: dict[str, GainRange | None] | list[str]
    fixed: dict[str, float] = {}
    constraints: list[ConstraintSpec] = []


class ComparisonSpec(_Strict):
    """Several controllers each tuned on the same scenarios and objectives (one sub-study
    per controller, named ``<name>-<controller>``)."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    controllers: dict[str, ControllerEntry] = Field(min_length=1)
    scenarios: list[ScenarioSpec] = Field(min_length=1)
    duration_s: float = Field(2.0, ge=0.01, le=3600)
    n_sub: int = Field(10, ge=1, le=1000)
    objectives: list[ObjectiveSpec] = Field(min_length=1, max_length=4)
    margins: Literal[MARGIN_MODES] = "default"  # type: ignore[valid-type]
    optimizer: OptimizerSpec = OptimizerSpec()
    storage: str | None = None
    plant: str | None = None
    _base_dir: Path | None = PrivateAttr(None)

    @field_validator("controllers")
    @classmethod
    def _registered(cls, v: dict) -> dict:
        for name in v:
            _registered_controller(name)
        return v

    @model_validator(mode="after")
    def _names(self):
        from .checks import check_names

        check_names(self)
        return self

    def with_base(self, base: str | Path) -> ComparisonSpec:
        self._base_dir = Path(base)
        return self

    def studies(self) -> list[StudySpec]:
        shared = self.model_dump(mode="python", exclude={"controllers", "name", "description"})
        out = []
        for ctrl, entry in self.controllers.items():
            d = {
                **shared,
                **entry.model_dump(mode="python"),
                "controller": ctrl,
                "name": f"{self.name}-{ctrl}",
                "description": f"{self.description} ({ctrl})",
            }
            sub = StudySpec.model_validate(d)
            out.append(sub.with_base(self._base_dir) if self._base_dir is not None else sub)
        return out


def _check_from_plant(spec) -> None:
    for i, sc in enumerate(spec.scenarios):
        u = sc.uncertainty
        if u is not None and u.from_plant:
            if spec.plant is None:
                raise ValueError(
                    f"scenarios.{i}.uncertainty.from_plant needs a study-level plant: PLANT.yaml"
                )
            if u.ranges is not None:
                raise ValueError(f"scenarios.{i}.uncertainty: give either from_plant or ranges, not both")


def check_from_plant_ranges(spec, plant) -> str | None:
    """``from_plant`` needs ranges from the plant file: the first scenario that would
    sample nothing (a plant file without 95 % intervals, e.g. a hand-written one) as an
    error message, else None — never a "robust" study of identical plants."""
    if plant is None or any(hi > lo for _, lo, hi in plant.uncertainty_ranges()):
        return None
    for i, sc in enumerate(spec.scenarios):
        if sc.uncertainty is not None and sc.uncertainty.from_plant:
            return (
                f"scenarios.{i}.uncertainty.from_plant: the plant file {str(plant.path)!r} has no "
                "estimates with 95 % intervals of non-zero width (a hand-written plant file?), so "
                "every sampled plant would be the nominal one; give uncertainty.ranges instead"
            )
    return None


def load_study_plant(plant: str | None, base: Path):
    """Load a study's plant file (path relative to the study file's folder)."""
    if plant is None:
        return None
    from ...calibration.plantfile import load_plant_file

    return load_plant_file(base / plant)


def load_study(path: str | Path) -> tuple[StudySpec, Path]:
    """Load and validate a single-controller study file; returns the spec and its folder."""
    spec, base = load_study_file(path)
    if isinstance(spec, ComparisonSpec):
        raise StudyError(f"{path}: is a comparison study (key 'controllers'); use load_study_file")
    return spec, base


_BOUND_ERRORS = ("greater_than", "greater_than_equal", "less_than", "less_than_equal")
_INT_ERRORS = ("int_from_float", "int_parsing", "int_type")


def _allowed_range(model: typing.Any, loc: tuple) -> str | None:
    """The bounds of the field at ``loc`` of ``model`` as text (``0.01 .. 3600``, ``> 0``), for
    a message naming both ends of the allowed range; None when the field is not found."""
    from pydantic import BaseModel

    def is_model(t) -> bool:
        return isinstance(t, type) and issubclass(t, BaseModel)

    field: typing.Any = None  # pydantic's FieldInfo of the key last stepped into
    for key in loc:
        if isinstance(key, int):
            continue  # a list index: ``model`` is already the item's model
        if not is_model(model) or key not in model.model_fields:
            return None
        field = model.model_fields[key]
        # step into a nested model, also through list[...], dict[..., ...] and X | None
        ann = field.annotation
        nested = [t for a in (typing.get_args(ann) or (ann,)) for t in (typing.get_args(a) or (a,))]
        model = next((t for t in nested if is_model(t)), None)
    if field is None:
        return None
    low: tuple[str, typing.Any] | None = None
    high: tuple[str, typing.Any] | None = None
    for m in field.metadata:
        for attr, op in (("ge", ">="), ("gt", ">")):
            if getattr(m, attr, None) is not None:
                low = (op, getattr(m, attr))
        for attr, op in (("le", "<="), ("lt", "<")):
            if getattr(m, attr, None) is not None:
                high = (op, getattr(m, attr))
    if low and high:
        if low[0] == ">=" and high[0] == "<=":
            return f"{low[1]:g} .. {high[1]:g}"
        return f"{low[0]} {low[1]:g} and {high[0]} {high[1]:g}"
    bound = low or high
    if bound:
        op, v = bound
        return f"{op} {v:g}"
    return None


def load_study_file(path: str | Path) -> tuple[StudySpec | ComparisonSpec, Path]:
    """Load and validate a study file (single-controller or comparison)."""
    from ...safe_io import InputError, load_yaml_file
    from .checks import check_file_paths, check_finite

    p = Path(path)
    try:
        data = load_yaml_file(p, "study file")
    except InputError as exc:
        raise StudyError(str(exc)) from None
    if not isinstance(data, dict):
        raise StudyError(f"{p}: expected a mapping of study keys at the top level")
    model = ComparisonSpec if "controllers" in data else StudySpec
    bad = check_finite(model, data)
    if bad:
        raise StudyError(f"{p}: {bad}")
    try:
        spec = model.model_validate(data)
        if spec.plant is not None:  # validate it now (relative to the study's folder, as written)
            from ...calibration.plantfile import PlantFileError

            try:
                loaded = load_study_plant(spec.plant, p.parent)
            except PlantFileError as exc:
                raise ValueError(f"plant: {exc}") from None  # the "{p}: " prefix is added below
            bad = check_from_plant_ranges(spec, loaded)
            if bad:
                raise ValueError(bad)  # one "{p}: " prefix, added below
        spec = spec.with_base(p.parent)
        if isinstance(spec, ComparisonSpec):
            spec.studies()
        bad = check_file_paths(spec, p.parent)
        if bad:
            raise ValueError(bad)
        return spec, p.parent
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(x) if str(x).isprintable() else repr(x) for x in err["loc"]) or "(top level)"
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        elif err["type"] == "literal_error":
            msg = f"got {err.get('input')!r}; allowed: {err['ctx']['expected']}"
        elif err["type"] in _BOUND_ERRORS and (allowed := _allowed_range(model, err["loc"])):
            msg = f"got {err.get('input')!r}; allowed: {allowed}"
        elif err["type"] in _INT_ERRORS and (allowed := _allowed_range(model, err["loc"])):
            msg = f"got {err.get('input')!r:.60}; allowed: integers {allowed}"
        return_msg = (
            f"{p}: {loc}: {msg}" if loc != "(top level)" or err["type"] != "value_error" else f"{p}: {msg}"
        )
        raise StudyError(return_msg) from None
    except StudyError:
        raise  # already names the file (once)
    except ValueError as exc:  # GainError / ScenarioError raised inside validators
        raise StudyError(f"{p}: {exc}") from None
