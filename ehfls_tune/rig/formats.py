"""The MATLAB script and the C header generated from a gain-file document
(``export --format matlab / c-header``, ``export --from APPROVED.yaml``).  Each names the
YAML gain file it comes from (relative to its own folder) and carries that file's checksum;
``check gains.h`` / ``check gains.m`` (:mod:`.derived`) compare it with that YAML."""

from __future__ import annotations

from pathlib import Path

from ..control import get_controller
from ..safe_io import atomic_write_text

__all__ = [
    "GAIN_FILE_LINE",
    "yaml_name_for",
    "matlab_text",
    "write_matlab",
    "write_c_header",
    "c_header_text",
]

#: the comment line naming the YAML gain file (``gain file: NAME``), after ``%`` or ``/*``
GAIN_FILE_LINE = "gain file: "


def yaml_name_for(path: str | Path) -> str:
    """The YAML gain file a ``.h`` / ``.m`` export at ``path`` names by default: the one of
    the same stem beside it (what ``export … -o STEM.yaml`` writes into the same folder)."""
    return Path(path).with_suffix(".yaml").name


def _header_lines(doc: dict, yaml_name: str) -> list[str]:
    """The three provenance lines every exported format starts with (as comments)."""
    prov = doc["provenance"]
    return [
        f"generated from the ehfls_tune YAML gain file (schema {doc['schema_version']}, {doc['checksum']});"
        " ehfls-tune check compares this file with it",
        f"{GAIN_FILE_LINE}{yaml_name}",
        f"study {prov.get('study')} trial {prov.get('trial')}, created {prov['created_utc']}",
    ]


def matlab_text(doc: dict, yaml_name: str) -> str:
    """The MATLAB script of a document naming the YAML file ``yaml_name``."""
    lines = [f"% {line}" for line in _header_lines(doc, yaml_name)] + [
        "ehfls = struct();",
        f"ehfls.controller = '{doc['controller']}';",
        f"ehfls.sample_rate_hz = {doc['sample_rate_hz']!r};",
        f"ehfls.checksum = '{doc['checksum']}';",
    ]
    if doc.get("timing"):  # the loop timing the gains are certified for (schema 3)
        lines.append(
            f"ehfls.delay_samples = {doc['timing']['delay_samples']};  % [samples of computation delay]"
        )
    for k, v in doc["options"].items():
        lines.append(f"ehfls.options.{k} = '{v}';")
    for group in ("gains", "nominal_model", "valve"):
        for k, q in doc[group].items():
            lines.append(f"ehfls.{group}.{k} = {q['value']!r};  % [{q['unit']}]")
    return "\n".join(lines) + "\n"


def write_matlab(doc: dict, path: str | Path, yaml_name: str | None = None) -> Path:
    """A MATLAB script defining struct ``ehfls`` (for Simulink / xPC target); ``yaml_name``:
    the YAML gain file it names (default :func:`yaml_name_for`)."""
    text = matlab_text(doc, yaml_name or yaml_name_for(path))
    return atomic_write_text(path, text, "MATLAB gain script")


def write_c_header(doc: dict, path: str | Path, yaml_name: str | None = None) -> Path:
    """The C header of :func:`c_header_text` (``yaml_name`` default :func:`yaml_name_for`)."""
    return atomic_write_text(path, c_header_text(doc, yaml_name or yaml_name_for(path)), "C gain header")


def c_header_text(doc: dict, yaml_name: str) -> str:
    """A C header with one ``static const`` struct per group (gains, model, valve).

    ``EHFLS_GAINS`` and ``EHFLS_MODEL`` initialise the gain and model structs of the
    generated controller code (``ehfls-tune codegen``, same typedefs), so they can be
    passed to ``ehfls_<controller>_step`` directly; the law hash and options are
    cross-checked with that code at compile time (``#error``).
    """
    from ..codegen import interface as itf
    from ..codegen.source import law_hash32

    ctrl = doc["controller"]
    C = ctrl.upper()
    guard = f"EHFLS_GAINS_{C}_H"
    out = [f"/* {line} */" for line in _header_lines(doc, yaml_name)] + [
        f"#ifndef {guard}",
        f"#define {guard}",
        "",
        f'#define EHFLS_CONTROLLER "{ctrl}"',
        f"#define EHFLS_SAMPLE_RATE_HZ {doc['sample_rate_hz']!r}",
        f'#define EHFLS_CHECKSUM "{doc["checksum"]}"',
    ]
    if doc.get("timing"):  # the loop timing the gains are certified for (schema 3)
        out.append(
            f"#define EHFLS_DELAY_SAMPLES {doc['timing']['delay_samples']}"
            "  /* samples from measurement to valve write the gains are certified for */"
        )
    for k, v in doc["options"].items():
        out.append(f'#define EHFLS_OPTION_{k.upper()} "{v}"')
    law = doc["provenance"].get("law_hash")
    if law:
        out += [
            f'#define EHFLS_LAW_HASH "{law}"',
            f"#define EHFLS_{C}_GAINS_LAW_HASH32 0x{law_hash32(law):08x}UL",
            f"#if defined(EHFLS_{C}_LAW_HASH32) && (EHFLS_{C}_LAW_HASH32 != EHFLS_{C}_GAINS_LAW_HASH32)",
            f'#error "ehfls_{ctrl}.h was generated from another law source than these gains were tuned with"',
            "#endif",
        ]
    for opt in get_controller(ctrl).options:
        O = opt.name.upper()
        out += [
            f"#define EHFLS_{C}_GAINS_OPTION_{O} {list(opt.choices).index(doc['options'][opt.name])}",
            f"#if defined(EHFLS_{C}_OPTION_{O}) && (EHFLS_{C}_OPTION_{O} != EHFLS_{C}_GAINS_OPTION_{O})",
            f'#error "ehfls_{ctrl}.h was generated for another {opt.name} option than these gains"',
            "#endif",
        ]
    values = {
        "gains": {k: q["value"] for k, q in doc["gains"].items()},
        "model": itf.model_values_from_document(doc),
    }
    for group, fields in (("gains", itf.gain_fields(ctrl)), ("model", itf.MODEL_FIELDS)):
        tname = itf.type_name(ctrl, group)
        out += [""] + itf.struct_typedef(ctrl, group, fields, guard=True)
        out += [f"static const {tname} EHFLS_{group.upper()} = {{"]
        out += [f"    .{f.name} = {values[group][f.name]!r}," for f in fields]
        out += ["};"]
    for group in ("nominal_model", "valve"):
        tname = f"ehfls_{ctrl}_{group}_t"
        out += ["", "typedef struct {"]
        out += [f"    double {k};  /* [{q['unit']}] */" for k, q in doc[group].items()]
        out += [f"}} {tname};", f"static const {tname} EHFLS_{group.upper()} = {{"]
        out += [f"    .{k} = {q['value']!r}," for k, q in doc[group].items()]
        out += ["};"]
    out += ["", f"#endif /* {guard} */", ""]
    return "\n".join(out)
