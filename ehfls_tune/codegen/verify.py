"""Does generated controller code belong to a gain file?  (``ehfls-tune check FILE --code DIR``)

The generated header states the toolkit version, the law source hash and the options it
was generated for; the gain file states the law hash the gains were tuned with
(``provenance.law_hash``) and its options.  A difference in either means the rig would
run another law than the one that was tuned.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from ..safe_io import InputError, read_text_file
from .source import law_hash


class CodeStampError(ValueError):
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
    }
