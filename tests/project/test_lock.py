"""The lock file CI installs covers every dependency, within pyproject's bounds, with hashes."""

from __future__ import annotations

import os
import re
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[2]
NUMERIC_STACK = ("numpy", "scipy", "numba", "casadi", "cvxpy", "clarabel", "optuna", "cmaes")


def _norm(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _locked() -> dict[str, tuple[str, int]]:
    """name -> (version, number of hashes) from requirements-lock.txt."""
    text = (ROOT / "requirements-lock.txt").read_text()
    out = {}
    for block in re.split(r"\n(?=[A-Za-z0-9])", text):
        m = re.match(r"([A-Za-z0-9_.\-]+)==([^\s\\;]+)", block)
        if m:
            out[_norm(m.group(1))] = (m.group(2), block.count("--hash=sha256:"))
    return out


def _declared() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return [Requirement(r) for r in project["dependencies"] + project["optional-dependencies"]["dev"]]


def test_every_declared_dependency_is_locked_within_its_bounds_with_hashes():
    locked = _locked()
    for req in _declared():
        name = _norm(req.name)
        assert name in locked, f"{req.name} is not in requirements-lock.txt"
        version, n_hashes = locked[name]
        assert req.specifier.contains(version, prereleases=True), f"{name}=={version} violates {req}"
        assert n_hashes >= 1, f"{name} has no hash"
    assert all(n >= 1 for _, n in locked.values())
    assert set(NUMERIC_STACK) <= set(locked)


@pytest.mark.skipif(os.environ.get("EHFLS_LOCKED") != "1", reason="only where .ci/run installed the lock")
def test_the_suite_runs_on_the_locked_numeric_stack():
    locked = _locked()
    for name in NUMERIC_STACK:
        assert metadata.version(name) == locked[name][0], name
