"""mypy, configured in pyproject.toml ([tool.mypy]), finds no error in the public API.

The checked files are ``ehfls_tune/api.py`` and the modules whose objects it hands out
(simulate, TuningProblem, the study spec, export, the error classes); the modules they import
are analysed silently (``follow_imports = silent``).  A probe file with one deliberate type
error is checked in the same run, so a checker that silently checks nothing fails here too.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

PROBE = """\
from ehfls_tune.api import open_results

wrong: int = open_results("results/quickstart")  # a StudyResults is not an int
"""


def _config() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["mypy"]


def test_the_config_checks_the_public_api():
    files = _config()["files"]
    assert "ehfls_tune/api.py" in files
    assert all((ROOT / f).is_file() for f in files), files
    assert _config()["follow_imports"] == "silent"


def test_mypy_finds_no_error_in_the_public_api(tmp_path):
    pytest.importorskip("mypy", reason="mypy is not installed (pip install -e '.[dev]')")
    probe = tmp_path / "probe_api_types.py"
    probe.write_text(PROBE)
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy",
            "--cache-dir",
            str(tmp_path / "cache"),
            *_config()["files"],
            str(probe),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    out = proc.stdout + proc.stderr
    errors = [line for line in out.splitlines() if re.search(r":\d+: error:", line)]
    in_api = [line for line in errors if not line.startswith(str(probe))]
    assert not in_api, f"{len(in_api)} type errors in the public API:\n" + "\n".join(in_api)
    # the probe's one error proves the checker ran and knows the API's types
    assert len(errors) == 1 and "StudyResults" in errors[0] and '"int"' in errors[0], out
