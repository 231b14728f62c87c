"""Plant files: an identified plant model with its intervals and provenance
(docs/calibration.md; JSON Schema ``ehfls_tune/schemas/plantfile-v1.json``).

A plant file is what ``ehfls-tune calibrate --plant-out`` writes and what ``simulate
--plant``, study files (``plant:``) and ``uncertainty: {from_plant: true}`` read.  It holds
every plant parameter (the estimated ones substituted into the nominal model), the
estimates with their 95 % intervals (``null`` for unidentifiable ones, which stay at the
nominal value), the force-sensor offset, the fit quality, and the provenance: the log's
sha256, its time range, the method and the toolkit version.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import Field, ValidationError

from .. import __version__
from ..errors import BadInput
from ..model.parameters import PAPER_PARAMETERS, PlantParameters
from ..model.scenarios import DEFAULT_UNCERTAINTY
from ..safe_io import InputError, atomic_write_text, load_yaml_text, read_text_file
from ..schema import Quantity, Strict, first_non_finite, source_revision
from .fit import FORCE_OFFSET, PARAMETERS, CalibrationError, CalibrationResult

__all__ = [
    "SCHEMA_VERSION",
    "SCHEMA_FILE",
    "PLANT_UNITS",
    "LOOP_SAMPLE_PERIOD_S",
    "PlantFileError",
    "Estimate",
    "PlantProvenance",
    "PlantFile",
    "LoadedPlant",
    "plant_document",
    "write_plant_file",
    "load_plant_file",
    "json_schema",
]

SCHEMA_VERSION = 1
SCHEMA_FILE = Path(__file__).resolve().parents[1] / "schemas" / f"plantfile-v{SCHEMA_VERSION}.json"

#: unit of every PlantParameters field in a plant file
PLANT_UNITS = {
    "bulk_modulus_Pa": "Pa",
    "total_volume_m3": "m^3",
    "piston_area_m2": "m^2",
    "moving_mass_kg": "kg",
    "viscous_damping_Ns_per_m": "N*s/m",
    "sensor_stiffness_N_per_m": "N/m",
    "valve_max_input_V": "V",
    "rated_flow_m3_per_s": "m^3/s",
    "rated_pressure_drop_Pa": "Pa",
    "leakage_m3_per_s_Pa": "m^3/(s*Pa)",
    "supply_pressure_Pa": "Pa",
    "sample_period_s": "s",
    "disturbance_bandwidth_rad_s": "rad/s",
}


#: the control loop's sample period [s] (docs/model.md: T_s = 1 ms).  The gains, the
#: integral sum, the discrete adaptation and the generated code are all per sample of this
#: loop, so a plant file must carry exactly this period; any other is refused, not taken.
LOOP_SAMPLE_PERIOD_S = PAPER_PARAMETERS.sample_period_s


class PlantFileError(BadInput):
    """A plant file that must not be used (one line: file, key, reason)."""


class Estimate(Strict):
    """One estimated parameter: value, unit, 95 % interval (null: unidentifiable)."""

    value: float
    unit: str
    ci95: tuple[float, float] | None = None
    identifiable: bool


class PlantProvenance(Strict):
    """Where the model came from.  A calibration fills every field; a hand-written plant
    file (e.g. a hypothetical true plant for a study) needs only ``method``."""

    method: str
    log: str | None = None
    log_sha256: str | None = Field(None, pattern=r"^[0-9a-f]{64}$")
    time_range_s: tuple[float, float] | None = None
    sample_rate_hz: float | None = Field(None, gt=0)
    n_samples: int | None = Field(None, ge=1)
    channels: list[str] = []
    disturbance_input: str | None = None
    n_starts: int | None = None
    n_sub: int | None = None
    validation_log: str | None = None
    validation_log_sha256: str | None = None
    toolkit_version: str | None = None
    source_revision: str | None = None
    created_utc: str | None = None
    note: str | None = None


class PlantFile(Strict):
    """The plant-file document (schema version 1)."""

    schema_version: int = Field(ge=1)
    kind: str = Field(pattern=r"^ehfls_plant$")
    parameters: dict[str, Quantity]
    estimates: dict[str, Estimate] = {}
    unidentifiable: list[str] = []
    fit: dict[str, Any] = {}
    provenance: PlantProvenance


@dataclass
class LoadedPlant:
    """A validated plant file."""

    path: Path
    sha256: str  # of the file's contents
    plant: PlantParameters
    estimates: dict[str, float]
    intervals: dict[str, tuple[float, float]]  # identifiable estimates only
    unidentifiable: list[str]
    force_offset_N: float
    doc: PlantFile

    def origin(self) -> dict:
        """Where a nominal model came from (recorded in exported gain files)."""
        prov = self.doc.provenance
        return {
            "plant_file": str(self.path),
            "plant_sha256": self.sha256,
            "log_sha256": prov.log_sha256,
            "method": prov.method,
        }

    def uncertainty_ranges(self) -> tuple[tuple[str, float, float], ...]:
        """Multiplicative factor ranges around this plant for ``from_plant`` sampling:
        the 95 % interval of each identifiable estimated plant parameter; the docs/model.md §2.4
        default range for an unidentifiable one of the four uncertain parameters; every
        other parameter stays at its value."""
        out = []
        for name, (lo, hi) in self.intervals.items():
            if PARAMETERS[name].plant_field:
                v = getattr(self.plant, name)
                out.append((name, lo / v, hi / v))
        for name in self.unidentifiable:
            if name in DEFAULT_UNCERTAINTY:
                out.append((name, *DEFAULT_UNCERTAINTY[name]))
        return tuple(out)


def plant_document(result: CalibrationResult, log, validation_log=None) -> dict:
    """The plant-file document of a calibration."""
    estimates = {}
    for n in result.names:
        ci = result.ci95[n]
        estimates[n] = {
            "value": float(result.estimates[n]),
            "unit": PARAMETERS[n].unit,
            "ci95": None if ci is None else [float(ci[0]), float(ci[1])],
            "identifiable": n not in result.unidentifiable,
        }
    fit: dict[str, Any] = {
        "fit_percent": result.fit_percent,
        "residual_std": result.residual_std,
        "correlation": result.correlation,
        "force_offset_N": result.force_offset_N,
        "ci95_method": result.ci95_method,
        "residual_whiteness": result.residual_whiteness,
    }
    if result.validation is not None:
        fit["validation_fit_percent"] = result.validation["fit_percent"]
    doc = {
        "schema_version": SCHEMA_VERSION,
        "kind": "ehfls_plant",
        "parameters": {
            f: {"value": float(getattr(result.plant, f)), "unit": u} for f, u in PLANT_UNITS.items()
        },
        "estimates": estimates,
        "unidentifiable": list(result.unidentifiable),
        "fit": fit,
        "provenance": {
            "log": str(log.path),
            "log_sha256": log.sha256,
            "time_range_s": [float(v) for v in log.time_range_s],
            "sample_rate_hz": 1.0 / log.sample_period_s,
            "n_samples": int(log.n_samples),
            "channels": list(result.channels),
            "disturbance_input": result.disturbance_source,
            "method": result.method,
            "n_starts": int(result.n_starts),
            "n_sub": int(result.n_sub),
            "validation_log": None if validation_log is None else str(validation_log.path),
            "validation_log_sha256": None if validation_log is None else validation_log.sha256,
            "toolkit_version": __version__,
            "source_revision": source_revision(),
            # no write time: the same log calibrated again gives the same bytes, so the same
            # sha256 — a study on the plant file stays the same problem (issue 22)
        },
    }
    bad = _non_finite(doc)
    if bad is not None:  # never written: a plant file holds finite numbers only
        raise CalibrationError(f"{log.path}: {bad[0]} is {bad[1]!r}; refused (no plant file written)")
    PlantFile.model_validate(doc)
    return doc


def write_plant_file(doc: dict, path: str | Path) -> Path:
    header = (
        "# ehfls_tune plant file (docs/calibration.md): an identified plant model, its 95 %\n"
        "# intervals and provenance.  Read by `simulate --plant`, study files (plant:) and\n"
        "# uncertainty: {from_plant: true}.\n"
    )
    return atomic_write_text(
        path, header + yaml.safe_dump(doc, sort_keys=False, allow_unicode=True), "plant file"
    )


def load_plant_file(path: str | Path) -> LoadedPlant:
    """Load and validate a plant file; every refusal is a one-line :class:`PlantFileError`."""
    p = Path(path)
    try:
        text = read_text_file(p, "plant file")
        data = load_yaml_text(text, str(p))
    except InputError as exc:
        raise PlantFileError(str(exc)) from None
    if not isinstance(data, dict):
        raise PlantFileError(f"{p}: expected a plant-file mapping")
    if data.get("kind") != "ehfls_plant":
        what = "a gain file" if "gains" in data and "controller" in data else f"kind {data.get('kind')!r}"
        raise PlantFileError(
            f"{p}: not a plant file ({what}; a plant file has kind: ehfls_plant, "
            "as calibrate --plant-out writes)"
        )
    bad = _non_finite(data)
    if bad is not None:
        raise PlantFileError(f"{p}: {bad[0]}: {bad[1]!r} is not finite; allowed: finite numbers")
    version = data.get("schema_version")
    if isinstance(version, int) and version > SCHEMA_VERSION:
        raise PlantFileError(
            f"{p}: schema_version {version} is newer than this toolkit reads "
            f"(<= {SCHEMA_VERSION}); upgrade ehfls_tune"
        )
    try:
        doc = PlantFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(_key(x) for x in err["loc"]) or "(top level)"
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"].removeprefix("Value error, ")
        raise PlantFileError(f"{p}: {loc}: {msg}") from None
    for f, unit in PLANT_UNITS.items():
        if f not in doc.parameters:
            raise PlantFileError(f"{p}: parameters.{f} missing")
        if doc.parameters[f].unit != unit:
            raise PlantFileError(f"{p}: parameters.{f}.unit {doc.parameters[f].unit!r}; expected {unit!r}")
    extra = set(doc.parameters) - set(PLANT_UNITS)
    if extra:
        raise PlantFileError(f"{p}: parameters: unknown key(s) {', '.join(_key(k) for k in sorted(extra))}")
    ts = doc.parameters["sample_period_s"].value
    if not math.isclose(ts, LOOP_SAMPLE_PERIOD_S, rel_tol=1e-9):
        raise PlantFileError(
            f"{p}: parameters.sample_period_s {ts:g} s; allowed: {LOOP_SAMPLE_PERIOD_S:g} s only "
            f"(the control loop's period, {1 / LOOP_SAMPLE_PERIOD_S:g} Hz; a log's own rate "
            "belongs in provenance.sample_rate_hz)"
        )
    try:
        plant = PlantParameters(**{f: q.value for f, q in doc.parameters.items()})
    except ValueError as exc:
        raise PlantFileError(f"{p}: parameters: {exc}") from None
    for name, cp in PARAMETERS.items():  # the estimable ones: within physics (docs/calibration.md)
        v = getattr(plant, name) if cp.plant_field else None
        if v is not None and not cp.low <= v <= cp.high:
            raise PlantFileError(
                f"{p}: parameters.{name} {v:g}; allowed: {cp.low:g} .. {cp.high:g} {cp.unit} "
                "(physically possible values)"
            )
    intervals: dict[str, tuple[float, float]] = {}
    for name, e in doc.estimates.items():
        if name not in PARAMETERS:
            raise PlantFileError(
                f"{p}: estimates.{_key(name)}: unknown parameter; allowed: {', '.join(PARAMETERS)}"
            )
        if e.unit != PARAMETERS[name].unit:
            raise PlantFileError(f"{p}: estimates.{name}.unit {e.unit!r}; expected {PARAMETERS[name].unit!r}")
        if PARAMETERS[name].plant_field and not math.isclose(e.value, getattr(plant, name), rel_tol=1e-12):
            raise PlantFileError(f"{p}: estimates.{name}.value {e.value!r} differs from parameters.{name}")
        if e.identifiable:
            if e.ci95 is None:
                raise PlantFileError(f"{p}: estimates.{name}.ci95 missing for an identifiable estimate")
            lo, hi = e.ci95
            positive = PARAMETERS[name].log
            if not (lo <= e.value <= hi) or (positive and lo <= 0):
                raise PlantFileError(
                    f"{p}: estimates.{name}.ci95 [{lo!r}, {hi!r}] must contain the value "
                    f"{e.value!r}" + (" and be > 0" if positive else "")
                )
            cp = PARAMETERS[name]
            if lo < cp.low or hi > cp.high:
                raise PlantFileError(
                    f"{p}: estimates.{name}.ci95 [{lo:g}, {hi:g}]; allowed: inside {cp.low:g} .. "
                    f"{cp.high:g} {cp.unit} (physically possible values)"
                )
            intervals[name] = (float(lo), float(hi))
        elif name not in doc.unidentifiable:
            raise PlantFileError(
                f"{p}: estimates.{name} is not identifiable but not listed in unidentifiable"
            )
    for name in doc.unidentifiable:
        if name not in doc.estimates or doc.estimates[name].identifiable:
            raise PlantFileError(f"{p}: unidentifiable: {name!r} is not an unidentifiable estimate")
    offset = doc.estimates[FORCE_OFFSET].value if FORCE_OFFSET in doc.estimates else 0.0
    return LoadedPlant(
        p,
        hashlib.sha256(text.encode("utf-8")).hexdigest(),
        plant,
        {n: e.value for n, e in doc.estimates.items()},
        intervals,
        list(doc.unidentifiable),
        float(offset),
        doc,
    )


def _key(k) -> str:
    """A key as a message shows it: printable as it is, else quoted (one line, always)."""
    return str(k) if str(k).isprintable() else repr(k)


def _non_finite(data) -> tuple[str, float] | None:
    """(key path as a message shows it, value) of the first non-finite number, else None."""
    hit = first_non_finite(data)
    return None if hit is None else (".".join(map(_key, hit[0])) or "(top level)", hit[1])


def json_schema() -> dict:
    """JSON Schema of the plant file (committed as ``ehfls_tune/schemas/plantfile-v1.json``)."""
    schema = PlantFile.model_json_schema()
    schema["$id"] = f"https://ehfls-tune.invalid/schemas/plantfile-v{SCHEMA_VERSION}.json"
    schema["title"] = "ehfls_tune plant file"
    return schema
