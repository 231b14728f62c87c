"""studies/calibration/example.sh writes only into its output folder (default
example-output/calibration, git-ignored): a run leaves `git status` as it was."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "studies" / "calibration" / "example.sh"


def _git(*args) -> subprocess.CompletedProcess:
    return subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True)


def _in_git_checkout() -> bool:
    return shutil.which("git") is not None and _git("rev-parse", "--is-inside-work-tree").returncode == 0


@pytest.mark.skipif(not _in_git_checkout(), reason="needs git and a git checkout of the repository")
def test_the_default_output_folder_is_git_ignored():
    assert _git("check-ignore", "-q", "example-output/calibration/comparison.md").returncode == 0
    assert "example-output/calibration" in SCRIPT.read_text()


@pytest.mark.slow
@pytest.mark.skipif(not _in_git_checkout(), reason="needs git and a git checkout of the repository")
def test_example_script_leaves_git_status_clean(tmp_path):
    """The whole script with a 256-trial search instead of 3000 (EXAMPLE_TRIALS)."""
    before = _git("status", "--porcelain").stdout
    out = tmp_path / "out"
    env = {
        **os.environ,
        "EHFLS_TUNE": f"{sys.executable} -m ehfls_tune.cli",
        "PYTHON": sys.executable,
        "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]),
        "EXAMPLE_TRIALS": "256",  # the first feasible trial of the committed run is trial 121
    }
    r = subprocess.run(["bash", str(SCRIPT), str(out)], capture_output=True, text=True, env=env, timeout=1800)
    assert r.returncode == 0, r.stderr[-2000:]
    for name in ("comparison.md", "calibrated_plant.yaml", "gains_nominal.yaml", "gains_calibrated.yaml"):
        assert (out / name).is_file(), name
    assert (out / "results" / "quickstart_calibrated" / "best.yaml").is_file()
    assert _git("status", "--porcelain").stdout == before
