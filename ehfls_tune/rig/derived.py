"""Rig files derived from an approved YAML gain file, and their check against it.

``export --from APPROVED.yaml -o gains.h`` (or ``.m``) writes the C header / MATLAB script
of an approved gain file: the file is verified as ``check`` verifies a YAML (bounded strict
read, schema, checksum), and the derived file carries *its* checksum and names it (relative
to the derived file's folder), byte for byte what ``export RESULTS -o gains.h`` writes
beside ``export RESULTS -o gains.yaml``.

``check gains.h`` / ``check gains.m`` (:func:`check_derived`) finds that YAML (or takes
``--against FILE.yaml``), writes the derived file again from it and compares: every value
(``#define`` and struct initialiser of the header, ``ehfls.…`` assignment of the script)
and then every byte.  The first difference is reported as (key, value in the file, value
the YAML gives) — or, when all values agree but a line does not, as that line.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

from ..safe_io import InputError, read_text_file
from .export import ExportError, check_export_target
from .formats import GAIN_FILE_LINE, c_header_text, matlab_text
from .gainfile import GainFileError, LoadedGains, load_gain_file

__all__ = [
    "DERIVED",
    "MAX_DERIVED_BYTES",
    "gain_document",
    "yaml_reference",
    "export_from",
    "file_values",
    "named_gain_file",
    "check_derived",
]

#: the derived formats: extension → (format, text of a document naming a YAML file)
DERIVED = {".h": ("c-header", c_header_text), ".m": ("matlab", matlab_text)}
#: a derived file is a few kB; refuse anything larger
MAX_DERIVED_BYTES = 1024 * 1024


def gain_document(g: LoadedGains) -> dict:
    """The plain document of a loaded gain file (what ``export`` rendered it from)."""
    return g.doc.model_dump(mode="python")


def yaml_reference(yaml_path: str | Path, out: str | Path) -> str:
    """How a derived file at ``out`` names the YAML ``yaml_path``: relative to ``out``'s
    folder, POSIX separators; a name that cannot sit in a comment line is refused."""
    name = Path(os.path.relpath(Path(yaml_path).resolve(), Path(out).resolve().parent)).as_posix()
    if not name.isprintable() or "*/" in name or len(name) > 400:
        raise ExportError(
            f"--from {str(yaml_path)!r}: its path relative to -o {str(out)!r} ({name!r}) cannot be "
            "written into the file's comment line (printable, no '*/', at most 400 characters)"
        )
    return name


def export_from(yaml_path: str | Path, out: str | Path, fmt: str | None = None) -> dict:
    """Write the ``fmt`` (``c-header`` / ``matlab``; None: the extension of ``out``) file of
    the approved gain file ``yaml_path`` to ``out``; returns the document.  The YAML is
    verified first (schema, checksum: one-line :class:`GainFileError`)."""
    fmt = check_export_target(out, fmt, inputs=[("the --from gain file", yaml_path)])
    if fmt not in ("c-header", "matlab"):
        raise ExportError(
            f"-o {str(out)!r}: --from derives the rig files of an approved gain file (.h: "
            "--format c-header, .m: --format matlab); the YAML is the approved file itself"
        )
    g = load_gain_file(yaml_path)
    doc = gain_document(g)
    text = dict(DERIVED.values())[fmt](doc, yaml_reference(yaml_path, out))
    from ..safe_io import atomic_write_text

    atomic_write_text(out, text, "C gain header" if fmt == "c-header" else "MATLAB gain script")
    return doc


# ------------------------------------------------------------------ reading a derived file

_C_DEFINE = re.compile(r"^#define (\w+) (.*?)\s*(?:/\*.*\*/)?\s*$")
_C_STRUCT = re.compile(r"^static const \w+ (\w+) = \{\s*$")
_C_FIELD = re.compile(r"^\s+\.(\w+) = (.*),\s*$")
_M_ASSIGN = re.compile(r"^(ehfls(?:\.\w+)+) = (.*?);\s*(?:%.*)?$")


def file_values(text: str, fmt: str) -> list[tuple[str, str]]:
    """(key, value as written) of every value of a derived file, in file order: a header's
    ``#define NAME VALUE`` (key NAME) and struct initialisers (``EHFLS_GAINS.h``), a
    script's ``ehfls.gains.h = …;``."""
    out: list[tuple[str, str]] = []
    struct = None
    for line in text.splitlines():
        if fmt == "matlab":
            m = _M_ASSIGN.match(line)
            if m:
                out.append((m.group(1), m.group(2).strip()))
            continue
        if line.startswith("};"):
            struct = None
        elif (m := _C_STRUCT.match(line)) is not None:
            struct = m.group(1)
        elif struct is not None and (m := _C_FIELD.match(line)) is not None:
            out.append((f"{struct}.{m.group(1)}", m.group(2).strip()))
        elif (m := _C_DEFINE.match(line)) is not None and m.group(2):
            out.append((m.group(1), m.group(2)))
    return out


def named_gain_file(text: str) -> str | None:
    """The YAML gain file a derived file names (its ``gain file: NAME`` comment line)."""
    for line in text.splitlines()[:5]:
        body = line.removeprefix("%").removeprefix("/*").removesuffix("*/").strip()
        if body.startswith(GAIN_FILE_LINE):
            return body[len(GAIN_FILE_LINE) :].strip()
    return None


def _same_value(a: str, b: str) -> bool:
    """Two written values are equal: as numbers when both are numbers, else as text."""
    try:
        x, y = float(a), float(b)
    except ValueError:
        return a == b
    return x == y or (math.isnan(x) and math.isnan(y))


def _first_line_difference(found: str, expected: str) -> dict:
    a, b = found.split("\n"), expected.split("\n")
    i = next((k for k in range(min(len(a), len(b))) if a[k] != b[k]), min(len(a), len(b)))
    return {
        "key": None,
        "line": i + 1,
        "in_file": a[i][:200] if i < len(a) else None,
        "in_yaml": b[i][:200] if i < len(b) else None,
    }


def check_derived(path: str | Path, against: str | Path | None = None) -> dict:
    """Compare a ``.h`` / ``.m`` export with the YAML gain file it names (or ``against``).

    Returns a JSON-able report: ``file``, ``format``, ``gain_file`` (the YAML compared with),
    ``named_gain_file`` (the name in the file, None if it names none), ``checksum`` (the
    YAML's), ``values_compared``, ``values_equal``, ``identical`` (every byte),
    ``differences`` (each ``key``, ``in_file``, ``in_yaml``; a value missing on one side is
    None; a line difference has ``key`` None and ``line``), ``first_difference`` and ``ok``
    (values equal and every byte identical).  A file that is not such an export, a named
    YAML that is missing, or a YAML that fails schema or checksum → one-line GainFileError.
    """
    p = Path(path)
    kind = DERIVED.get(p.suffix.lower())
    if kind is None:
        raise GainFileError(f"{p}: not a derived rig file; allowed: .h (C header) or .m (MATLAB script)")
    fmt, render = kind
    try:
        text = read_text_file(p, "derived gain file", max_bytes=MAX_DERIVED_BYTES)
    except InputError as exc:
        raise GainFileError(str(exc)) from None
    if not text.startswith(("% generated from the ehfls_tune", "/* generated from the ehfls_tune")):
        kind = "a C header" if fmt == "c-header" else "a MATLAB script"
        raise GainFileError(
            f"{p}: not {kind} written by ehfls-tune export (such a file names its YAML gain "
            "file and is generated from it by export --from; check compares the two)"
        )
    name = named_gain_file(text)
    if against is not None:
        yaml_path = Path(against)
    elif name is None:
        raise GainFileError(
            f"{p}: names no YAML gain file (exported before the 'gain file:' line); give --against FILE.yaml"
        )
    else:
        yaml_path = p.parent / name
        if not yaml_path.is_file():
            raise GainFileError(
                f"{p}: names the gain file {name!r} ({yaml_path}), which is missing; put the approved "
                "YAML there or give --against FILE.yaml"
            )
    g = load_gain_file(yaml_path)  # schema and checksum, as check FILE.yaml
    doc = gain_document(g)
    expected = render(doc, name if name is not None else yaml_reference(yaml_path, p))
    found_values, want_values = file_values(text, fmt), dict(file_values(expected, fmt))
    found = dict(found_values)
    diffs = [
        {"key": k, "in_file": found.get(k), "in_yaml": v}
        for k, v in want_values.items()
        if k not in found or not _same_value(found[k], v)
    ]
    diffs += [{"key": k, "in_file": v, "in_yaml": None} for k, v in found_values if k not in want_values]
    identical = text == expected
    if not diffs and not identical:
        diffs.append(_first_line_difference(text, expected))
    return {
        "file": str(p),
        "format": fmt,
        "gain_file": str(yaml_path),
        "named_gain_file": name,
        "controller": g.controller,
        "checksum": doc["checksum"],
        "values_compared": len(want_values),
        "values_equal": not any(d["key"] is not None for d in diffs),
        "identical": identical,
        "differences": diffs,
        "first_difference": diffs[0] if diffs else None,
        "ok": not diffs,
    }
