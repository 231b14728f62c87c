"""ruff lint and format, configured in pyproject.toml ([tool.ruff]), hold for the whole tree."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# ---------------------------------------------------------------------------------------
# LEAD: set to True in the commit that applies the formatter once to the merged tree:
#     ruff check --fix --select I . && ruff format .
# Until then import order (I001) and `ruff format --check` are not asserted, so that the
# branches merged before it need not touch each other's import blocks and layout.
TREE_FORMATTED = False
# ---------------------------------------------------------------------------------------


def _ruff() -> list[str]:
    try:
        from ruff.__main__ import find_ruff_bin
        return [find_ruff_bin()]
    except ImportError:
        exe = shutil.which("ruff")
        if exe is None:
            pytest.skip("ruff is not installed (pip install -e '.[dev]')")
        return [exe]


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([*_ruff(), *args], cwd=ROOT, capture_output=True, text=True, timeout=300,
                          check=False)


def test_ruff_check_finds_nothing():
    extra = [] if TREE_FORMATTED else ["--extend-ignore", "I001"]
    r = _run("check", "--no-cache", "--output-format", "concise", *extra, ".")
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]


@pytest.mark.skipif(not TREE_FORMATTED, reason="the tree is formatted once after the issue-12 merge "
                                                "(see TREE_FORMATTED in this file)")
def test_ruff_format_changes_nothing():
    r = _run("format", "--check", "--no-cache", ".")
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
