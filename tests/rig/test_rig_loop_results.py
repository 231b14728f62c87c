"""The committed results hold on the loop as the rig runs it (issue 20): every committed
single-objective best.yaml, simulated by the engine on its own scenarios with rig sensors and
the rig code's one sample of computation delay, saturates at most 2 % of the samples, its RMSE
is at most 3x its RMSE on the ideal loop, and it stays bounded with one more sample of delay.
The figures come from benchmarks/rig_loop.py (the same function)."""

import importlib.util
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("bench_rig_loop", ROOT / "benchmarks" / "rig_loop.py")
rig_loop = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rig_loop)


def _single_objective_best_files():
    out = []
    for p in sorted(ROOT.glob("results/**/best.yaml")):
        doc = yaml.safe_load(p.read_text())
        if len(doc["provenance"].get("objectives", {})) == 1:
            out.append(p)
    return out


@pytest.mark.parametrize("path", _single_objective_best_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_committed_gains_hold_on_the_rig_loop(path):
    r = rig_loop.loop_figures(path)
    assert r["rig"]["bounded"] and r["rig"]["saturation_fraction"] <= 0.02, r
    assert r["rig"]["rmse_N"] <= 3 * r["ideal"]["rmse_N"], r
    assert r["rig+1"]["bounded"], r


def test_the_old_ideal_quickstart_gains_collapse_on_the_rig_loop(tmp_path):
    """The evidence check can fail: the ideal-loop quickstart gains committed before issue 20
    (tests/data/ideal_loop_quickstart.yaml) chatter at the valve limits on the rig loop."""
    r = rig_loop.loop_figures(ROOT / "tests" / "data" / "ideal_loop_quickstart.yaml")
    assert r["ideal"]["rmse_N"] < 11 and r["ideal"]["saturation_fraction"] == 0
    assert r["rig"]["saturation_fraction"] > 0.3 and r["rig"]["rmse_N"] > 50 * r["ideal"]["rmse_N"]
