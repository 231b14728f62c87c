"""The rig gain file: versioned, self-describing, checksummed (docs/export-files.md).

A gain file carries the controller, its gains with units, the nominal plant model the
controller was tuned for (the θ's the rig code needs), the valve limits, provenance
(study, trial, optimiser, recorded objective values, scenarios, toolkit version, source
revision, UTC time), the loop timing the gains were tuned and certified for (schema 3:
``timing``; older files have none and mean the ideal loop, delay 0), stability certificates,
and a SHA-256 checksum over the whole file (schemas 2 and 3: every byte except the
``checksum:`` line itself; schema 1 files, whose checksum covers only what the rig
controller executes, are still read).

Nothing in a gain file is trusted blindly: it is read bounded and strictly (no YAML
aliases, no duplicate keys), the provenance is validated with the study-file scenario
models, and the re-simulation that ``check`` runs from it is bounded in size.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import ConfigDict, Field, ValidationError, field_validator, model_validator

from .. import __version__
from ..calibration.plantfile import LOOP_SAMPLE_PERIOD_S
from ..control import GainError, get_controller
from ..errors import BadInput
from ..model.parameters import PlantParameters
from ..model.scenarios import MAX_DELAY_SAMPLES, ScenarioError, check_delay_samples, timing_dict
from ..safe_io import InputError, atomic_write_text, load_yaml_text, read_text_file
from ..schema import Quantity as _FiniteQuantity
from ..schema import Strict, Text, numeric_stack, source_revision
from ..tuning.spec.scenario import ScenarioSpec
from .formats import write_c_header, write_matlab

__all__ = [
    "SCHEMA_VERSION",
    "READABLE_VERSIONS",
    "MAX_GAIN_FILE_BYTES",
    "MAX_SCENARIOS",
    "MAX_CHECK_SAMPLES",
    "MAX_CHECK_SUBSTEPS",
    "DEFAULT_DURATION_S",
    "DEFAULT_N_SUB",
    "SCHEMA_FILE",
    "MODEL_FIELDS",
    "VALVE_FIELDS",
    "THETA_UNITS",
    "GainFileError",
    "LOOP_SAMPLE_RATE_HZ",
    "Quantity",
    "Provenance",
    "Certificates",
    "Timing",
    "GainFile",
    "LoadedGains",
    "compute_checksum",
    "YAML_HEADER",
    "file_checksum",
    "render_yaml",
    "build_document",
    "write_yaml",
    "WRITERS",
    "load_gain_file",
    "json_schema",
]

SCHEMA_VERSION = 3
#: schema versions this toolkit reads (1: checksum over the executed part only; 1 and 2: no
#: ``timing``, i.e. tuned for the ideal loop, delay 0)
READABLE_VERSIONS = (1, 2, 3)
#: a gain file is a few kB (a robust study's provenance ~ 30 kB); refuse anything larger
MAX_GAIN_FILE_BYTES = 1024 * 1024
#: budget of the re-simulation ``check`` runs from the provenance (duration and n_sub
#: have the study-file limits; this bounds the whole run: memory and time)
MAX_SCENARIOS = 64
MAX_CHECK_SAMPLES = 4_000_000  # Σ instances × samples: ~ 320 MB of engine inputs
MAX_CHECK_SUBSTEPS = 200_000_000  # Σ instances × samples × n_sub: ~ 10–20 s of engine time
DEFAULT_DURATION_S = 2.0
DEFAULT_N_SUB = 10
SCHEMA_FILE = Path(__file__).resolve().parents[1] / "schemas" / f"gainfile-v{SCHEMA_VERSION}.json"

#: nominal-model and valve entries: field of PlantParameters → (file key, unit)
MODEL_FIELDS = {
    "bulk_modulus_Pa": ("bulk_modulus", "Pa"),
    "total_volume_m3": ("total_volume", "m^3"),
    "piston_area_m2": ("piston_area", "m^2"),
    "moving_mass_kg": ("moving_mass", "kg"),
    "viscous_damping_Ns_per_m": ("viscous_damping", "N*s/m"),
    "sensor_stiffness_N_per_m": ("sensor_stiffness", "N/m"),
    "leakage_m3_per_s_Pa": ("leakage", "m^3/(s*Pa)"),
    "disturbance_bandwidth_rad_s": ("disturbance_bandwidth", "rad/s"),
}
VALVE_FIELDS = {
    "valve_max_input_V": ("u_max", "V"),
    "rated_flow_m3_per_s": ("rated_flow", "m^3/s"),
    "rated_pressure_drop_Pa": ("rated_pressure_drop", "Pa"),
    "supply_pressure_Pa": ("supply_pressure", "Pa"),
}
THETA_UNITS = {
    "theta1": "m^2/kg",
    "theta2": "1/s",
    "theta3": "1/kg",
    "theta4": "N/(m^3)",
    "theta5": "1/s",
    "theta6": "Pa/m^3",
}


class GainFileError(BadInput):
    """A gain file that must not be used (one line: file, key, reason)."""


#: the one sample rate a gain file may carry: the control loop's (plant files: the same
#: LOOP_SAMPLE_PERIOD_S).  The gains, the integral sum and the discrete adaptation are per
#: sample of that loop, so a file at another rate would simulate another loop.
LOOP_SAMPLE_RATE_HZ = 1.0 / LOOP_SAMPLE_PERIOD_S


def _rate_error(p: Path, rate) -> GainFileError:
    shown = (
        f"{rate:g} Hz"
        if isinstance(rate, (int, float)) and not isinstance(rate, bool)
        else _printable(repr(rate), 60)
    )
    return GainFileError(
        f"{p}: sample_rate_hz {shown}; allowed: {LOOP_SAMPLE_RATE_HZ:g} Hz only (the control loop's "
        f"rate, T_s = {LOOP_SAMPLE_PERIOD_S:g} s; the gains are per sample of that loop)"
    )


class Quantity(_FiniteQuantity):
    unit: Text  # printable, one line: a gain file's units are written into C and MATLAB comments


class Provenance(Strict):
    """Where the gains come from; ``scenarios``, ``duration_s`` and ``n_sub`` drive the
    re-simulation of ``check`` and are validated like a study file's (docs/study-files.md)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    study: Text | None = None
    study_hash: Text | None = None
    trial: int | None = Field(None, ge=0, le=2**63 - 1)
    origin: Text | None = None
    optimizer: Text | None = None
    seed: int | None = Field(None, ge=0, le=2**63 - 1)
    objectives: dict[Text, float] = Field({}, max_length=64)
    per_scenario: dict[Text, float] = Field({}, max_length=65_536)
    scenarios: list[ScenarioSpec] = Field([], max_length=MAX_SCENARIOS)
    duration_s: float | None = Field(None, ge=0.01, le=3600)
    n_sub: int | None = Field(None, ge=1, le=1000)
    toolkit_version: Text
    source_revision: Text
    created_utc: Text
    nominal_model_origin: dict[Text, Any] | None = None  # where nominal_model came from (plant file)
    law_hash: Text | None = None  # the law source the gains were tuned with (absent in old files)
    versions: dict[Text, Text] | None = Field(None, max_length=32)  # numeric stack (absent in old files)

    def check_run_size(self, sample_rate_hz: float) -> tuple[int, int, int]:
        """(instances, samples per run, n_sub) of the re-simulation; over the budget of
        ``check`` → ValueError (one line, with the allowed maximum)."""
        n_samples = round((self.duration_s or DEFAULT_DURATION_S) * sample_rate_hz)
        n_inst = sum(s.uncertainty.n_plants if s.uncertainty else 1 for s in self.scenarios)
        n_sub = self.n_sub or DEFAULT_N_SUB
        work = n_inst * n_samples
        if work > MAX_CHECK_SAMPLES:
            raise ValueError(
                f"provenance.scenarios: re-simulating {n_inst} instance(s) × {n_samples} samples "
                f"= {work}; allowed: at most {MAX_CHECK_SAMPLES} instance-samples"
            )
        if work * n_sub > MAX_CHECK_SUBSTEPS:
            raise ValueError(
                f"provenance.n_sub: re-simulating {work} instance-samples × n_sub {n_sub} = "
                f"{work * n_sub} RK4 substeps; allowed: at most {MAX_CHECK_SUBSTEPS}"
            )
        return n_inst, n_samples, n_sub


class Certificates(Strict):
    q_margin_lmi: dict[str, Any] | None = None
    sampled_data: dict[str, Any] | None = None
    violations: list[str] = []


class Timing(Strict):
    """The loop timing the gains were tuned and certified for (docs/model.md §2.5)."""

    delay_samples: int = Field(ge=0, le=MAX_DELAY_SAMPLES)
    sample_period_s: float

    @field_validator("delay_samples", mode="before")
    @classmethod
    def _delay(cls, v):
        try:
            return check_delay_samples(v, "")
        except ScenarioError as exc:
            raise ValueError(str(exc)) from None

    @field_validator("sample_period_s")
    @classmethod
    def _period(cls, v: float) -> float:
        if not math.isclose(v, LOOP_SAMPLE_PERIOD_S, rel_tol=1e-9):
            raise ValueError(
                f"{v!r:.30}; allowed: {LOOP_SAMPLE_PERIOD_S:g} s only (the control loop's sample period)"
            )
        return v


class GainFile(Strict):
    """The gain-file document (schema versions 1 to 3)."""

    schema_version: int = Field(ge=1, le=SCHEMA_VERSION)
    controller: Text
    options: dict[Text, Text] = {}
    sample_rate_hz: float = Field(
        ge=1,
        le=100_000,
        description="the control loop's rate; the toolkit reads only 1000 Hz (1/LOOP_SAMPLE_PERIOD_S): "
        "the gains are per sample of that loop",
    )
    gains: dict[Text, Quantity] = Field(max_length=64)
    nominal_model: dict[Text, Quantity] = Field(max_length=64)
    valve: dict[Text, Quantity] = Field(max_length=64)
    timing: Timing | None = None
    provenance: Provenance
    certificates: Certificates
    checksum: Text

    @model_validator(mode="after")
    def _timing_from_v3(self):
        if self.schema_version >= 3 and self.timing is None:
            raise ValueError(
                "timing missing (schema 3 records the loop timing: delay_samples, sample_period_s)"
            )
        if self.schema_version < 3 and self.timing is not None:
            raise ValueError(f"timing is a schema-3 key; this file says schema_version {self.schema_version}")
        return self


@dataclass
class LoadedGains:
    """A validated gain file: what the simulator and the check need."""

    path: Path
    controller: str
    gains: dict[str, float]
    options: dict[str, str]
    nominal: PlantParameters
    doc: GainFile

    @property
    def delay_samples(self) -> int:
        """Samples of computation delay the gains were tuned and certified for (0 for a file
        from before schema 3, which records no timing: the ideal loop)."""
        return self.doc.timing.delay_samples if self.doc.timing is not None else 0

    @property
    def timing(self) -> dict:
        """:func:`~ehfls_tune.model.scenarios.timing_dict` of :attr:`delay_samples`."""
        return timing_dict(self.delay_samples)


# ----------------------------------------------------------------- writing


def _checksummed_part(doc: dict) -> dict:
    return {
        k: doc[k]
        for k in (
            "schema_version",
            "controller",
            "options",
            "sample_rate_hz",
            "gains",
            "nominal_model",
            "valve",
        )
    }


def compute_checksum(doc: dict) -> str:
    """Schema 1: sha256 over the canonical JSON (sorted keys, repr floats) of the executed part."""
    blob = json.dumps(_checksummed_part(doc), sort_keys=True, separators=(",", ":")).encode()
    return "sha256:" + hashlib.sha256(blob).hexdigest()


_CHECKSUM_LINE = re.compile(r"^checksum:[^\n]*(\n|$)", re.M)
YAML_HEADER = (
    "# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum\n"
    "# covers every byte of this file except the checksum line.\n"
)


def file_checksum(text: str) -> str:
    """Schema 2: sha256 of the file's text without its ``checksum:`` line (line ends as LF)."""
    body = _CHECKSUM_LINE.sub("", text.replace("\r\n", "\n"), count=1)
    return "sha256:" + hashlib.sha256(body.encode("utf-8")).hexdigest()


def render_yaml(doc: dict) -> str:
    """The YAML text of a document; sets ``doc["checksum"]`` to the checksum of that text."""
    body = {k: v for k, v in doc.items() if k != "checksum"}
    text = YAML_HEADER + yaml.safe_dump(body, sort_keys=False, allow_unicode=True)
    doc["checksum"] = file_checksum(text)
    return text + f"checksum: {doc['checksum']}\n"


def build_document(
    controller: str,
    gains: dict[str, float],
    options: dict[str, str],
    nominal: PlantParameters,
    provenance: dict,
    certificates: dict,
    delay_samples: int = 0,
    created_utc: str | None = None,
) -> dict:
    """The gain-file document as plain data (checksum of its YAML text filled in);
    ``delay_samples``: the loop timing the gains were tuned and certified for;
    ``created_utc``: when the gains were made (a trial's completion time, so that exporting
    the same trial twice gives the same bytes; default: now)."""
    from ..codegen.source import law_hash

    spec = get_controller(controller)
    gains = spec.resolve(None, gains)
    opts = spec.resolve_options(None, options)
    model = {
        key: {"value": float(getattr(nominal, f)), "unit": unit} for f, (key, unit) in MODEL_FIELDS.items()
    }
    for i, (name, unit) in enumerate(THETA_UNITS.items()):
        model[name] = {"value": float(nominal.theta[i]), "unit": unit}
    doc = {
        "schema_version": SCHEMA_VERSION,
        "controller": spec.name,
        "options": opts,
        "sample_rate_hz": 1.0 / nominal.sample_period_s,
        "gains": {n: {"value": float(v), "unit": spec.gain(n).unit} for n, v in gains.items()},
        "nominal_model": model,
        "valve": {
            key: {"value": float(getattr(nominal, f)), "unit": unit}
            for f, (key, unit) in VALVE_FIELDS.items()
        },
        "timing": {k: v for k, v in timing_dict(delay_samples).items() if k != "description"},
        "provenance": {
            "toolkit_version": __version__,
            "source_revision": source_revision(),
            "created_utc": created_utc or _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "law_hash": law_hash(spec.name),
            "versions": numeric_stack(),
            **provenance,
        },
        "certificates": {"violations": [], **certificates},
    }
    render_yaml(doc)
    GainFile.model_validate(doc)
    return doc


def write_yaml(doc: dict, path: str | Path) -> Path:
    """The YAML gain file (atomic write; an unwritable path is a one-line OutputError)."""
    return atomic_write_text(path, render_yaml(doc), "gain file")


WRITERS = {"yaml": write_yaml, "matlab": write_matlab, "c-header": write_c_header}


# ----------------------------------------------------------------- loading


#: what ``check`` and ``simulate --gains`` read is the YAML file; these are generated from it
_GENERATED = {".m": "a MATLAB script", ".h": "a C header", ".c": "a C file", ".hpp": "a C++ header"}


def _printable(text: str, limit: int = 200) -> str:
    """One line of at most ``limit`` characters (control characters escaped)."""
    out = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    return out if len(out) <= limit else out[:limit] + "…"


def load_gain_file(path: str | Path) -> LoadedGains:
    """Load and validate a YAML gain file; every refusal is a one-line :class:`GainFileError`.

    Order: bounded strict read (binary, huge, aliases, duplicate keys refused) → schema
    (keys, types, ranges, provenance scenarios as in study files) → checksum (schema 2:
    the whole file) → units, gains, θ consistency.
    """
    p = Path(path)
    kind = _GENERATED.get(p.suffix.lower())
    if kind is not None:
        raise GainFileError(
            f"{p}: is {kind} ({p.suffix}); simulate --gains reads the YAML gain file — .m and "
            ".h files are generated from it by export --format matlab/c-header (check FILE.h / "
            "FILE.m compares one with its YAML)"
        )
    try:
        text = read_text_file(p, "gain file", max_bytes=MAX_GAIN_FILE_BYTES)
    except InputError as exc:
        raise GainFileError(str(exc)) from None
    if text.lstrip().startswith(("% generated from the ehfls_tune", "/* generated from the ehfls_tune")):
        raise GainFileError(
            f"{p}: is a MATLAB/C file generated from a gain file; simulate --gains reads the "
            "YAML gain file it was generated from (check FILE.h / FILE.m compares them)"
        )
    try:
        data = load_yaml_text(text, str(p))
    except InputError as exc:  # also an integer of > 4300 digits, a date out of range
        raise GainFileError(str(exc)) from None
    if not isinstance(data, dict):
        raise GainFileError(f"{p}: expected a gain-file mapping")
    if data.get("kind") == "ehfls_plant" or ("parameters" in data and "controller" not in data):
        raise GainFileError(
            f"{p}: not a gain file (a plant file; a gain file names its controller and gains, "
            "as export writes — give a plant file with --plant)"
        )
    version = data.get("schema_version")
    if isinstance(version, int) and not isinstance(version, bool) and version > SCHEMA_VERSION:
        raise GainFileError(
            f"{p}: schema_version {version} is newer than this toolkit reads "
            f"(<= {SCHEMA_VERSION}); upgrade ehfls_tune"
        )
    try:
        doc = GainFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(x) for x in err["loc"])
        if loc == "sample_rate_hz" and err["type"] in ("greater_than_equal", "less_than_equal"):
            raise _rate_error(p, err.get("input")) from None
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"].removeprefix("Value error, ")
        if err["type"] in ("string_pattern_mismatch", "string_too_long"):
            msg = "must be printable text on one line, at most 200 characters"
        if err["type"] == "literal_error":
            msg += f"; got {_printable(repr(err.get('input')), 60)}"
        raise GainFileError(_printable(f"{p}: {loc + ': ' if loc else ''}{msg}", 400)) from None
    try:
        spec = get_controller(doc.controller)
        for name, q in doc.gains.items():
            g = spec.gain(name)
            if g.normalises is not None:
                raise GainFileError(
                    f"{p}: gains.{name}: a gain file holds raw gains; "
                    f"write {g.normalises} (the normalised form is derived)"
                )
            if q.unit != g.unit and q.unit not in g.legacy_units:
                raise GainFileError(f"{p}: gains.{name}.unit {q.unit!r}; expected {g.unit!r}")
        missing = [g.name for g in spec.gains if g.name not in doc.gains and g.optional_default is None]
        if missing:
            raise GainFileError(f"{p}: gains: missing {', '.join(missing)} for controller {spec.name!r}")
        gains = spec.resolve(None, {n: q.value for n, q in doc.gains.items()})
        options = spec.resolve_options(None, doc.options)
    except GainError as exc:
        raise GainFileError(f"{p}: {exc}") from None
    expected_units = dict(MODEL_FIELDS.values()) | THETA_UNITS
    for group, expected in (("nominal_model", expected_units), ("valve", dict(VALVE_FIELDS.values()))):
        have = getattr(doc, group)
        for key, unit in expected.items():
            if key not in have:
                raise GainFileError(f"{p}: {group}.{key} missing")
            if have[key].unit != unit:
                raise GainFileError(f"{p}: {group}.{key}.unit {have[key].unit!r}; expected {unit!r}")
        extra = set(have) - set(expected)
        if extra:
            raise GainFileError(f"{p}: {group}: unknown key(s) {', '.join(sorted(extra))}")
    if not math.isclose(doc.sample_rate_hz, LOOP_SAMPLE_RATE_HZ, rel_tol=1e-9):
        raise _rate_error(p, doc.sample_rate_hz)  # the plant files' rule (calibration/plantfile.py)
    for i, sc in enumerate(doc.provenance.scenarios):  # consistent (files are read by check only)
        try:
            sc.build(doc.provenance.duration_s or DEFAULT_DURATION_S, p.parent)
        except ValueError as exc:
            raise GainFileError(_printable(f"{p}: provenance.scenarios.{i}: {exc}", 400)) from None
    expected_checksum = file_checksum(text) if doc.schema_version >= 2 else compute_checksum(data)
    if expected_checksum != doc.checksum:
        what = (
            "the file was edited after export"
            if doc.schema_version >= 2
            else "the file was edited after export (gains, model or valve changed)"
        )
        raise GainFileError(f"{p}: checksum mismatch — {what}; re-export it")
    fields = {f: doc.nominal_model[key].value for f, (key, _) in MODEL_FIELDS.items()}
    fields |= {f: doc.valve[key].value for f, (key, _) in VALVE_FIELDS.items()}
    try:
        nominal = PlantParameters(sample_period_s=1.0 / doc.sample_rate_hz, **fields)
    except ValueError as exc:
        raise GainFileError(f"{p}: {exc}") from None
    for i, name in enumerate(THETA_UNITS):
        if not math.isclose(doc.nominal_model[name].value, nominal.theta[i], rel_tol=1e-12):
            raise GainFileError(f"{p}: nominal_model.{name} does not follow from the physical parameters")
    return LoadedGains(p, spec.name, gains, options, nominal, doc)


def json_schema() -> dict:
    """JSON Schema of the gain file (committed as ``ehfls_tune/schemas/gainfile-v3.json``)."""
    schema = GainFile.model_json_schema()
    schema["$id"] = f"https://ehfls-tune.invalid/schemas/gainfile-v{SCHEMA_VERSION}.json"
    schema["title"] = "ehfls_tune rig gain file"
    return schema
