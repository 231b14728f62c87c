"""Helpers of the gain-file hardening tests: a fresh schema-2 gain file, edits that keep
(re-seal) or break its checksum, and the one-line-error assertion."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from ehfls_tune.rig.gainfile import YAML_HEADER, build_document, file_checksum, load_gain_file, write_yaml

DATA = Path(__file__).resolve().parent / "data" / "results"


def make_gain_file(path: Path) -> Path:
    """A schema-2 gain file with the gains, model and provenance of the committed tiny_step
    best.yaml (no certificate computation: the recorded ones are carried over)."""
    g = load_gain_file(DATA / "tiny_step" / "best.yaml")
    prov = g.doc.provenance.model_dump(
        mode="json", exclude_none=True, exclude={"toolkit_version", "source_revision", "created_utc"}
    )
    certs = g.doc.certificates.model_dump(mode="json", exclude_none=True)
    certs["sampled_data"] = {**certs.get("sampled_data", {}), "requirements": {}}  # no margin requirements
    doc = build_document(g.controller, g.gains, g.options, g.nominal, prov, certs)
    return write_yaml(doc, path)


def seal(text: str) -> str:
    """``text`` with its checksum line replaced by the right one (what a hostile editor does)."""
    body = re.sub(r"(?m)^checksum:[^\n]*\n?", "", text)
    if not body.endswith("\n"):
        body += "\n"
    return body + f"checksum: {file_checksum(body)}\n"


def edited(path: Path, edit, out: Path, reseal: bool = True) -> Path:
    """Apply ``edit(doc)`` to the gain file's data, dump it and (by default) re-seal it."""
    d = yaml.safe_load(path.read_text())
    d.pop("checksum")
    edit(d)
    text = YAML_HEADER + yaml.safe_dump(d, sort_keys=False) + "checksum: sha256:" + "0" * 64 + "\n"
    out.write_text(seal(text) if reseal else text)
    return out


def assert_one_line_error(r, *needles: str) -> str:
    """exit status 2, exactly one non-empty output line, no traceback, every needle in it."""
    out = r.output
    lines = [ln for ln in out.splitlines() if ln.strip()]
    assert r.exit_code == 2, (r.exit_code, out, r.exception)
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert len(lines) == 1, out
    assert "Traceback" not in out
    assert lines[0].startswith("ehfls-tune: error"), lines[0]
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]
