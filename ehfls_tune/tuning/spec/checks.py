"""Study-file checks that pydantic's field types do not make by themselves.

* strict numbers: YAML ``true``/``false`` is refused where a number is expected;
* every number finite (``.inf``, ``.nan`` refused at load time, with the key and range);
* a constraint takes only the bound it uses (``min`` for ``q_margin``, none for
  ``sampled_data``, ``max`` for metric constraints);
* safe study names, distinct objectives;
* ``file`` signals: paths resolve inside the study file's folder, contents hashed.
"""

from __future__ import annotations

import hashlib
import math
import types
import typing
from pathlib import Path

from pydantic import BaseModel, ConfigDict, model_validator

from ...schema import first_non_finite

__all__ = [
    "FILE_KEYS",
    "bool_where_number",
    "StrictModel",
    "check_finite",
    "MARGIN_BOUNDS",
    "check_constraint_bounds",
    "check_names",
    "check_file_paths",
    "file_digests",
    "changed_files",
    "BYTES_PER_INSTANCE_SAMPLE",
    "BYTES_PER_BATCH_RUN",
    "MAX_RUN_BYTES",
    "run_memory",
    "check_run_size",
]

FILE_KEYS = ("reference_file", "disturbance_file")


# ---------------------------------------------------------------- strict numbers


def _args(ann) -> tuple:
    origin = typing.get_origin(ann)
    if origin in (typing.Union, types.UnionType):
        return typing.get_args(ann)
    return (ann,)


def _wants_number(ann) -> bool:
    args = _args(ann)
    return any(a in (int, float) for a in args) and bool not in args


def _find_bool(ann, value, path: str) -> str | None:
    if isinstance(value, bool):
        return path if _wants_number(ann) else None
    for a in _args(ann):
        origin, sub = typing.get_origin(a), typing.get_args(a)
        if origin is dict and isinstance(value, dict) and len(sub) == 2:
            for k, v in value.items():
                hit = _find_bool(sub[1], v, f"{path}.{k}")
                if hit:
                    return hit
        elif origin in (tuple, list) and isinstance(value, (list, tuple)) and sub:
            for i, v in enumerate(value):
                hit = _find_bool(
                    sub[0]
                    if origin is list or len(sub) == 1 or sub[-1] is Ellipsis
                    else sub[min(i, len(sub) - 1)],
                    v,
                    f"{path}.{i}",
                )
                if hit:
                    return hit
    return None


def bool_where_number(model: type[BaseModel], data):
    """Refuse ``true``/``false`` given for a numeric field (pydantic would read 1/0)."""
    if not isinstance(data, dict):
        return data
    for name, field in model.model_fields.items():
        key = field.alias or name
        for k in (key, name):
            if k in data:
                hit = _find_bool(field.annotation, data[k], k)
                if hit:
                    raise ValueError(f"{hit}: got a boolean (true/false); allowed: a number")
                break
    return data


class StrictModel(BaseModel):
    """Base of the study-file models: unknown keys refused, frozen, no booleans for numbers."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    @model_validator(mode="before")
    @classmethod
    def _no_bool_numbers(cls, data):  # strict types: YAML true/false is not a number
        return bool_where_number(cls, data)


# ---------------------------------------------------------------- finite numbers


def _model_of(ann):
    for a in _args(ann):
        if isinstance(a, type) and issubclass(a, BaseModel):
            return a
        origin, sub = typing.get_origin(a), typing.get_args(a)
        if origin in (dict, list, tuple) and sub:
            inner = _model_of(sub[-1] if origin is dict else sub[0])
            if inner is not None:
                return inner
    return None


def _field(model: type[BaseModel], key: str):
    """The field of ``model`` named or aliased ``key`` (None: none)."""
    return model.model_fields.get(key) or next(
        (f for f in model.model_fields.values() if f.alias == key), None
    )


def _range_of(model, key: str) -> str:
    """'> 0, <= 3600' from the field's pydantic constraints (empty when unknown)."""
    field = _field(model, key) if model is not None else None
    if field is None:
        return ""
    parts = []
    for m in field.metadata:
        for attr, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            v = getattr(m, attr, None)
            if v is not None:
                parts.append(f"{op} {v:g}")
    return ", ".join(parts)


def check_finite(model: type[BaseModel], data) -> str | None:
    """First non-finite number in ``data`` as 'key=value; allowed: …' with the field's range
    where the model declares one (None: all finite)."""
    hit = first_non_finite(data)
    if hit is None:
        return None
    keys, value = hit
    owner: type[BaseModel] | None = model  # the model that declares the last key
    for k in keys[:-1]:
        if isinstance(k, str) and owner is not None:
            field = _field(owner, k)
            owner = _model_of(field.annotation) if field is not None else owner
    rng = _range_of(owner, str(keys[-1])) if keys and isinstance(keys[-1], str) else ""
    where = ".".join(map(str, keys))
    return f"{where}={value}; allowed: finite numbers" + (f" {rng}" if rng else "")


# ---------------------------------------------------------------- constraints, names


#: the bound each margin constraint takes: type → (key, low, high, low allowed)
MARGIN_BOUNDS = {
    "gain_margin": ("min_dB", 0.0, 40.0, True),
    "phase_margin": ("min_deg", 0.0, 90.0, True),
    "delay_margin": ("min_samples", 0.0, 20.0, True),
    "sampled_data": ("max_radius", 0.0, 1.0, False),
}


def check_constraint_bounds(c) -> None:
    """A constraint takes only the bound it uses, in its allowed range."""
    margin_keys = {k for k, *_ in MARGIN_BOUNDS.values()}
    own = MARGIN_BOUNDS.get(c.type, (None,))[0]
    for key in sorted(margin_keys - {own}):
        if getattr(c, key) is not None:
            allowed = next(t for t, (k, *_) in MARGIN_BOUNDS.items() if k == key)
            raise ValueError(f"constraint {c.type} takes no '{key}' ({key} belongs to {allowed})")
    if own is not None:
        _, lo, hi, closed = MARGIN_BOUNDS[c.type]
        v = getattr(c, own)
        if v is not None and not (math.isfinite(v) and (lo <= v if closed else lo < v) and v <= hi):
            raise ValueError(
                f"constraint {c.type}: {own}={v}; allowed: {lo:g} {'<=' if closed else '<'} {own} <= {hi:g}"
            )
    if c.type in MARGIN_BOUNDS and (c.min is not None or c.max is not None):
        raise ValueError(
            f"constraint {c.type} takes no 'min' or 'max' (its bound is '{own}')"
            if c.type != "sampled_data"
            else "constraint sampled_data takes no 'min' or 'max' (it is the certificate itself; "
            "a bound on the spectral radius is 'max_radius')"
        )
    if c.type == "q_margin" and c.max is not None:
        raise ValueError("constraint q_margin takes 'min' only (λ_min(Q) >= min)")
    from .labels import FREQUENCY_METRICS

    if c.type in FREQUENCY_METRICS:
        if c.max is not None or not (math.isfinite(c.min) and c.min >= 0):
            raise ValueError(f"constraint {c.type} takes 'min' only; allowed: finite values >= 0 Hz")
        return
    if c.type not in ("q_margin",) + tuple(MARGIN_BOUNDS) and c.min is not None:
        raise ValueError(f"constraint {c.type} takes 'max' only (worst case <= max)")


def check_names(spec) -> None:
    """Safe study name (one path component) and distinct objectives."""
    from .names import FolderError, check_study_name

    try:
        check_study_name(spec.name, "name")
    except FolderError as exc:
        raise ValueError(str(exc)) from None
    labels = [o.label for o in spec.objectives]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise ValueError(f"objectives: {', '.join(dup)} given twice; allowed: distinct objectives")


# ---------------------------------------------------------------- recorded signal files


def _scenario_files(spec):
    for i, s in enumerate(spec.scenarios):
        for key in FILE_KEYS:
            v = getattr(s, key)
            if v is not None:
                yield i, key, v


def check_file_paths(spec, base: Path) -> str | None:
    """A scenario file must resolve inside the study file's folder (None: all do)."""
    root = Path(base).resolve()
    for i, key, v in _scenario_files(spec):
        if "\x00" in v:
            return f"scenarios.{i}.{key}: contains a NUL character"
        target = (root / v).resolve()
        if not target.is_relative_to(root):
            return (
                f"scenarios.{i}.{key} {v!r} leaves the study file's folder {str(root)!r}; allowed: "
                "a path inside that folder (put the recording beside the study file)"
            )
    return None


def file_digests(spec, base: Path) -> dict[str, str]:
    """sha256 of each recorded signal file, keyed 'scenario.key' ('missing' when unreadable)."""
    out = {}
    for i, key, v in _scenario_files(spec):
        p = Path(base) / v
        try:
            if not p.is_file():  # a FIFO or device would block or never end: the loader says why
                raise OSError
            h = hashlib.sha256()
            with open(p, "rb") as fh:
                for chunk in iter(lambda: fh.read(1 << 20), b""):
                    h.update(chunk)
            out[f"{i}.{key}"] = h.hexdigest()
        except OSError:
            out[f"{i}.{key}"] = "missing"
    return out


def changed_files(spec, recorded: dict[str, str], now: dict[str, str]) -> str | None:
    """'scenarios.0.reference_file 'x.csv'' of the first file whose sha256 differs (None: none)."""
    for key, digest in now.items():
        if key in recorded and recorded[key] != digest:
            i, field = key.split(".", 1)
            return f"scenarios.{i}.{field} {getattr(spec.scenarios[int(i)], field)!r}"
    return None


# ---------------------------------------------------------------- run size

#: bytes of engine input per instance-sample (reference 4, disturbance 1, noise 5 doubles),
#: doubled while :func:`~ehfls_tune.model.scenarios.build_instances` assembles them
BYTES_PER_INSTANCE_SAMPLE = 2 * 10 * 8
#: bytes of engine state and metrics per candidate × instance of a batch
BYTES_PER_BATCH_RUN = (58 + 6) * 8
#: memory ``run`` may allocate for a study's scenarios and one batch (all workers together)
MAX_RUN_BYTES = 4_000_000_000


def run_memory(spec, workers: int = 1) -> tuple[int, int, int]:
    """(instances, samples per run, bytes) a run of ``spec`` (a study or comparison study)
    allocates for its scenario arrays and one batch, times the local ``workers``."""
    n_inst = sum(s.uncertainty.n_plants if s.uncertainty else 1 for s in spec.scenarios)
    n_samples = max(int(math.ceil(spec.duration_s / 1e-3 - 1e-9)), 1)  # the 1 kHz loop
    need = (
        n_inst * n_samples * BYTES_PER_INSTANCE_SAMPLE
        + spec.optimizer.batch_size * n_inst * BYTES_PER_BATCH_RUN
    )
    return n_inst, n_samples, need * max(int(workers), 1)


def check_run_size(spec, where, workers: int = 1) -> None:
    """Refuse (one-line ValueError naming the file, the keys and the allowed size) a study
    whose scenarios and batches would need more than :data:`MAX_RUN_BYTES` — before anything
    is allocated (a 3600 s study on 64 plants needs ~37 GB)."""
    n_inst, n_samples, need = run_memory(spec, workers)
    if need <= MAX_RUN_BYTES:
        return
    plants = ", ".join(f"{s.uncertainty.n_plants}" if s.uncertainty else "1" for s in spec.scenarios[:8]) + (
        ", …" if len(spec.scenarios) > 8 else ""
    )
    w = f" × workers {workers}" if workers > 1 else ""
    raise ValueError(
        f"{where}: duration_s {spec.duration_s:g} s ({n_samples} samples) × {n_inst} instance(s) "
        f"({len(spec.scenarios)} scenario(s), uncertainty.n_plants {plants}), optimizer.batch_size "
        f"{spec.optimizer.batch_size}{w} need about {need / 1e9:.1f} GB; allowed: at most "
        f"{MAX_RUN_BYTES / 1e9:g} GB (shorten duration_s, or fewer plants, scenarios or batch_size)"
    )
