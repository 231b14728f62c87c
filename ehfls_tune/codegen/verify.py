"""Does generated controller code belong to a gain file?  (``ehfls-tune check FILE --code DIR``)

The generated header states the toolkit version, the law source hash and the options it
was generated for; the gain file states the law hash the gains were tuned with
(``provenance.law_hash``) and its options.  A difference in either means the rig would
run another law than the one that was tuned.  The stamps are not trusted on their own:
the code is generated again from the law (the gain file's controller and options) and
both files in DIR must equal it byte for byte — an edited operator, constant or guard
is reported with the file and its first differing line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import CertificateFailure
from ..safe_io import InputError, read_text_file
from .source import law_hash

__all__ = ["CodeStampError", "CodeStamp", "read_stamp", "compare_code", "regenerated_differences"]


class CodeStampError(CertificateFailure):
    """Generated code that cannot be read or is incomplete (one line)."""


@dataclass(frozen=True)
class CodeStamp:
    controller: str
    header: Path
    toolkit_version: str
    law_hash: str
    options: dict[str, str]


def _define(text: str, name: str, path: Path) -> str:
    m = re.search(rf'^#define {name} "([^"\n]*)"', text, re.M)
    if m is None:
        raise CodeStampError(f"{path}: no {name} — not a header written by ehfls-tune codegen")
    return m.group(1)


def read_stamp(code_dir: str | Path, controller: str) -> CodeStamp:
    """The stamp of ``DIR/ehfls_<controller>.h`` (and its ``.c``, which must agree)."""
    d = Path(code_dir)
    header, source = d / f"ehfls_{controller}.h", d / f"ehfls_{controller}.c"
    if not d.is_dir():
        raise CodeStampError(f"--code {str(d)!r}: not a folder (give the -o folder of ehfls-tune codegen)")
    if not header.is_file() or not source.is_file():
        found = sorted(p.name for p in d.glob("ehfls_*.h"))
        raise CodeStampError(
            f"{d}: no ehfls_{controller}.h and ehfls_{controller}.c"
            + (f" (found {', '.join(found)})" if found else "")
            + f"; generate them with: ehfls-tune codegen --controller {controller} -o {d}"
        )
    try:
        text, src = read_text_file(header, "generated header"), read_text_file(source, "generated source")
    except InputError as exc:
        raise CodeStampError(str(exc)) from None
    C = controller.upper()
    digest = _define(text, f"EHFLS_{C}_LAW_HASH", header)
    m = re.search(r"Law source hash: (sha256:[0-9a-f]+)", src)
    if m is None or m.group(1) != digest:
        raise CodeStampError(
            f"{source}: law hash {m.group(1) if m else '(none)'} differs from "
            f"{header.name}'s {digest} — header and source of different generations"
        )
    opts = _define(text, f"EHFLS_{C}_OPTIONS", header)
    options = dict(item.split("=", 1) for item in opts.split(",") if "=" in item)
    return CodeStamp(controller, header, _define(text, f"EHFLS_{C}_TOOLKIT_VERSION", header), digest, options)


def compare_code(
    controller: str, options: dict[str, str], gain_law_hash: str | None, code_dir: str | Path
) -> dict:
    """JSON-able comparison of a gain file (controller, options, law hash) with generated code.

    ``matches`` is False when the law hashes or the options differ, or when the gain file
    states no law hash (exported before law hashes were recorded: cannot be verified).
    """
    stamp = read_stamp(code_dir, controller)
    problems = []
    if gain_law_hash is None:
        problems.append(
            "the gain file states no law hash (exported by an older toolkit); "
            "re-export it to verify it against generated code"
        )
    elif gain_law_hash != stamp.law_hash:
        problems.append(
            f"law source mismatch: gains tuned with {gain_law_hash}, "
            f"{stamp.header.name} generated from {stamp.law_hash}"
        )
    if stamp.options != dict(options):
        problems.append(f"options mismatch: gain file {dict(options)}, {stamp.header.name} {stamp.options}")
    current = law_hash(controller)
    files = regenerated_differences(controller, options, stamp.header.parent)
    for name, diff in files.items():
        if not diff["identical"]:
            problems.append(
                f"{Path(code_dir) / name}: differs from the code generated from the law at line "
                f"{diff['first_difference_line']} (found {diff['found']!r}, generated {diff['generated']!r})"
            )
    return {
        "dir": str(Path(code_dir)),
        "header": str(stamp.header),
        "toolkit_version": stamp.toolkit_version,
        "law_hash": stamp.law_hash,
        "gain_file_law_hash": gain_law_hash,
        "options": stamp.options,
        "toolkit_law_hash": current,
        "code_is_current": stamp.law_hash == current,
        "matches": not problems,
        "problems": problems,
        "sources_identical": all(f["identical"] for f in files.values()),
        "files": files,
    }


def _first_difference(found: bytes, generated: bytes) -> dict:
    """Where two files first differ: 1-based line and the two lines (None past the end)."""
    if found == generated:
        return {"identical": True, "first_difference_line": None, "found": None, "generated": None}
    a, b = found.split(b"\n"), generated.split(b"\n")
    i = next((k for k in range(min(len(a), len(b))) if a[k] != b[k]), min(len(a), len(b)))

    def line(lines, k):
        return lines[k].decode("utf-8", "replace")[:200] if k < len(lines) else None

    return {"identical": False, "first_difference_line": i + 1, "found": line(a, i), "generated": line(b, i)}


def regenerated_differences(controller: str, options: dict[str, str], code_dir: Path) -> dict[str, dict]:
    """Each generated file in ``code_dir`` against the code generated now from the law with
    ``options`` (file name → identical, first differing line, the two lines)."""
    from ..safe_io import InputError, read_bytes_file
    from .generate import generate_code

    code = generate_code(controller, options)
    out = {}
    for name, text in ((code.header_name, code.header), (code.source_name, code.source)):
        try:  # bounded, regular files only, as read_stamp read them
            found = read_bytes_file(Path(code_dir) / name, "generated code")
        except InputError as exc:
            raise CodeStampError(str(exc)) from None
        out[name] = _first_difference(found, text.encode("utf-8"))
    return out
