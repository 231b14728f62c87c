"""The rig gain file: versioned, self-describing, checksummed (docs/export-files.md).

A gain file carries the controller, its gains with units, the nominal plant model the
controller was tuned for (the θ's the rig code needs), the valve limits, provenance
(study, trial, optimiser, recorded objective values, scenarios, toolkit version, source
revision, UTC time), stability certificates, and a SHA-256 checksum over everything the
rig controller executes (controller, options, sample rate, gains, model, valve).
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from .. import __version__
from ..control import GainError, get_controller
from ..model.parameters import PlantParameters

SCHEMA_VERSION = 1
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
THETA_UNITS = {"theta1": "m^2/kg", "theta2": "1/s", "theta3": "1/kg", "theta4": "N/(m^3)",
               "theta5": "1/s", "theta6": "Pa/m^3"}


class GainFileError(ValueError):
    """A gain file that must not be used (one line: file, key, reason)."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Quantity(_Strict):
    value: float
    unit: str

    @field_validator("value")
    @classmethod
    def _finite(cls, v: float) -> float:
        if not math.isfinite(v):
            raise ValueError("value must be finite")
        return v


class Provenance(_Strict):
    study: str | None = None
    study_hash: str | None = None
    trial: int | None = None
    origin: str | None = None
    optimizer: str | None = None
    seed: int | None = None
    objectives: dict[str, float] = {}
    per_scenario: dict[str, float] = {}
    scenarios: list[dict[str, Any]] = []
    duration_s: float | None = None
    n_sub: int | None = None
    nominal_model_origin: dict[str, Any] | None = None
    toolkit_version: str
    source_revision: str
    created_utc: str


class Certificates(_Strict):
    q_margin_lmi: dict[str, Any] | None = None
    sampled_data: dict[str, Any] | None = None
    violations: list[str] = []


class GainFile(_Strict):
    """The gain-file document (schema version 1)."""

    schema_version: int = Field(ge=1)
    controller: str
    options: dict[str, str] = {}
    sample_rate_hz: float = Field(gt=0)
    gains: dict[str, Quantity]
    nominal_model: dict[str, Quantity]
    valve: dict[str, Quantity]
    provenance: Provenance
    certificates: Certificates
    checksum: str


@dataclass
class LoadedGains:
    """A validated gain file: what the simulator and the check need."""

    path: Path
    controller: str
    gains: dict[str, float]
    options: dict[str, str]
    nominal: PlantParameters
    doc: GainFile


# ----------------------------------------------------------------- writing


def source_revision() -> str:
    """git revision of the toolkit source (``unknown`` outside a checkout), ``+dirty`` if edited."""
    root = Path(__file__).resolve().parents[2]
    try:
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--", "ehfls_tune"],
                               capture_output=True, text=True, timeout=5).stdout.strip()
        return rev + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _checksummed_part(doc: dict) -> dict:
    return {k: doc[k] for k in ("schema_version", "controller", "options", "sample_rate_hz", "gains",
                                "nominal_model", "valve")}


def compute_checksum(doc: dict) -> str:
    """sha256 over the canonical JSON (sorted keys, repr floats) of the executed part."""
    blob = json.dumps(_checksummed_part(doc), sort_keys=True, separators=(",", ":")).encode()
    return "sha256:" + hashlib.sha256(blob).hexdigest()


def build_document(controller: str, gains: dict[str, float], options: dict[str, str],
                   nominal: PlantParameters, provenance: dict, certificates: dict) -> dict:
    """The gain-file document as plain data (checksum filled in)."""
    spec = get_controller(controller)
    gains = spec.resolve(None, gains)
    opts = spec.resolve_options(None, options)
    model = {key: {"value": float(getattr(nominal, f)), "unit": unit} for f, (key, unit) in MODEL_FIELDS.items()}
    for i, (name, unit) in enumerate(THETA_UNITS.items()):
        model[name] = {"value": float(nominal.theta[i]), "unit": unit}
    doc = {
        "schema_version": SCHEMA_VERSION,
        "controller": spec.name,
        "options": opts,
        "sample_rate_hz": 1.0 / nominal.sample_period_s,
        "gains": {n: {"value": float(v), "unit": spec.gain(n).unit} for n, v in gains.items()},
        "nominal_model": model,
        "valve": {key: {"value": float(getattr(nominal, f)), "unit": unit} for f, (key, unit) in VALVE_FIELDS.items()},
        "provenance": {"toolkit_version": __version__, "source_revision": source_revision(),
                       "created_utc": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
                       **provenance},
        "certificates": {"violations": [], **certificates},
    }
    doc["checksum"] = compute_checksum(doc)
    GainFile.model_validate(doc)
    return doc


def write_yaml(doc: dict, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header = ("# ehfls_tune rig gain file (docs/export-files.md). Do not edit by hand: the checksum\n"
              "# covers controller, options, sample rate, gains, nominal model and valve.\n")
    path.write_text(header + yaml.safe_dump(doc, sort_keys=False, allow_unicode=True))
    return path


def _header_lines(doc: dict) -> list[str]:
    """The two provenance lines every exported format starts with (as comments)."""
    prov = doc["provenance"]
    return [f"ehfls_tune gain file, schema {doc['schema_version']}, {doc['checksum']}",
            f"study {prov.get('study')} trial {prov.get('trial')}, created {prov['created_utc']}"]


def write_matlab(doc: dict, path: str | Path) -> Path:
    """A MATLAB script defining struct ``ehfls`` (for Simulink / xPC target)."""
    lines = [f"% {line}" for line in _header_lines(doc)] + [
             "ehfls = struct();",
             f"ehfls.controller = '{doc['controller']}';",
             f"ehfls.sample_rate_hz = {doc['sample_rate_hz']!r};",
             f"ehfls.checksum = '{doc['checksum']}';"]
    for k, v in doc["options"].items():
        lines.append(f"ehfls.options.{k} = '{v}';")
    for group in ("gains", "nominal_model", "valve"):
        for k, q in doc[group].items():
            lines.append(f"ehfls.{group}.{k} = {q['value']!r};  % [{q['unit']}]")
    path = Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path


def write_c_header(doc: dict, path: str | Path) -> Path:
    """A C header with one ``static const`` struct per group (gains, model, valve)."""
    ctrl = doc["controller"]
    guard = f"EHFLS_GAINS_{ctrl.upper()}_H"
    out = [f"/* {line} */" for line in _header_lines(doc)] + [
           f"#ifndef {guard}", f"#define {guard}", "",
           f"#define EHFLS_CONTROLLER \"{ctrl}\"",
           f"#define EHFLS_SAMPLE_RATE_HZ {doc['sample_rate_hz']!r}",
           f"#define EHFLS_CHECKSUM \"{doc['checksum']}\""]
    for k, v in doc["options"].items():
        out.append(f"#define EHFLS_OPTION_{k.upper()} \"{v}\"")
    for group in ("gains", "nominal_model", "valve"):
        tname = f"ehfls_{ctrl}_{group}_t"
        out += ["", "typedef struct {"]
        out += [f"    double {k};  /* [{q['unit']}] */" for k, q in doc[group].items()]
        out += [f"}} {tname};", f"static const {tname} EHFLS_{group.upper()} = {{"]
        out += [f"    .{k} = {q['value']!r}," for k, q in doc[group].items()]
        out += ["};"]
    out += ["", f"#endif /* {guard} */", ""]
    path = Path(path)
    path.write_text("\n".join(out))
    return path


WRITERS = {"yaml": write_yaml, "matlab": write_matlab, "c-header": write_c_header}


# ----------------------------------------------------------------- loading


def load_gain_file(path: str | Path) -> LoadedGains:
    """Load and validate a YAML gain file; every refusal is a one-line :class:`GainFileError`."""
    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text())
    except OSError as exc:
        raise GainFileError(f"{p}: cannot read ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise GainFileError(f"{p}: not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise GainFileError(f"{p}: expected a gain-file mapping")
    version = data.get("schema_version")
    if isinstance(version, int) and version > SCHEMA_VERSION:
        raise GainFileError(f"{p}: schema_version {version} is newer than this toolkit reads "
                            f"(<= {SCHEMA_VERSION}); upgrade ehfls_tune")
    try:
        doc = GainFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(x) for x in err["loc"])
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"].removeprefix("Value error, ")
        raise GainFileError(f"{p}: {loc}: {msg}") from None
    try:
        spec = get_controller(doc.controller)
        for name, q in doc.gains.items():
            g = spec.gain(name)
            if q.unit != g.unit:
                raise GainFileError(f"{p}: gains.{name}.unit {q.unit!r}; expected {g.unit!r}")
        missing = [g.name for g in spec.gains if g.name not in doc.gains and g.optional_default is None]
        if missing:
            raise GainFileError(f"{p}: gains: missing {', '.join(missing)} for controller {spec.name!r}")
        gains = spec.resolve(None, {n: q.value for n, q in doc.gains.items()})
        options = spec.resolve_options(None, doc.options)
    except GainError as exc:
        raise GainFileError(f"{p}: {exc}") from None
    expected_units = {key: unit for key, unit in MODEL_FIELDS.values()} | THETA_UNITS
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
    if compute_checksum(data) != doc.checksum:
        raise GainFileError(f"{p}: checksum mismatch — the file was edited after export "
                            "(gains, model or valve changed); re-export it")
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
    """JSON Schema of the gain file (committed as ``ehfls_tune/schemas/gainfile-v1.json``)."""
    schema = GainFile.model_json_schema()
    schema["$id"] = f"https://ehfls-tune.invalid/schemas/gainfile-v{SCHEMA_VERSION}.json"
    schema["title"] = "ehfls_tune rig gain file"
    return schema
