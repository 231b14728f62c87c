"""Comparison results (app/comparison.py) on the committed tiny_compare: the PI rows written
again from its sub-study equal the committed comparison.csv and comparison.md rows, and the
root's output rule refuses what a comparison did not write, naming the file."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from types import SimpleNamespace

import pandas as pd
import pytest

from ehfls_tune.app.comparison import MD_MARK, check_comparison_root, write_comparison
from ehfls_tune.tuning.spec.names import FolderError
from ehfls_tune.tuning.spec.study_file import StudySpec, load_study_file

DATA = Path(__file__).resolve().parents[1] / "data"
COMPARE = DATA / "results" / "tiny_compare"


@pytest.fixture
def spec():
    return load_study_file(DATA / "studies" / "tiny_compare.yaml")[0]


def test_pi_rows_written_again_equal_the_committed_tables(tmp_path, spec):
    meta = json.loads((COMPARE / "pi" / "study.json").read_text())
    sub = StudySpec.model_validate(meta["spec"])
    best = int(
        next(
            line for line in (COMPARE / "pi/summary.md").read_text().splitlines() if "Best trial" in line
        ).split()[-1]
    )
    run = SimpleNamespace(spec=sub, info={"best_trial": best}, results_dir=COMPARE / "pi")
    pi_only = spec.model_copy(update={"controllers": {"pi": spec.controllers["pi"]}})
    table = write_comparison(pi_only, DATA / "studies", [run], tmp_path)
    committed = pd.read_csv(COMPARE / "comparison.csv")
    want = committed[committed.controller == "pi"].reset_index(drop=True)
    pd.testing.assert_frame_equal(table, want, check_exact=False, rtol=1e-9)
    md = (tmp_path / "comparison.md").read_text().splitlines()
    assert md[0] == f"# tiny_compare{MD_MARK}"
    committed_md = (COMPARE / "comparison.md").read_text().splitlines()
    assert [x for x in md if x.startswith("| pi |")] == [x for x in committed_md if x.startswith("| pi |")]
    assert sorted(p.name for p in tmp_path.glob("traces_*.png")) == [
        "traces_multisine_random_ideal.png",
        "traces_multisine_step_ideal.png",
    ]


def test_root_rule_keeps_its_own_tables_and_refuses_others(tmp_path, spec):
    root = tmp_path / "tiny_compare"
    shutil.copytree(COMPARE, root)
    check_comparison_root(spec, root)  # its own tables: may be written again
    two = spec.model_copy(update={"controllers": {k: spec.controllers[k] for k in ("pi", "rasmc")}})
    with pytest.raises(
        FolderError, match=r"holds results of controller\(s\) abc that this comparison \(pi, rasmc\)"
    ):
        check_comparison_root(two, root)
    md = root / "comparison.md"
    md.write_text("# notes\n")
    with pytest.raises(FolderError, match=rf"{md} is not a comparison summary written by ehfls_tune"):
        check_comparison_root(spec, root)
    check_comparison_root(spec, root, overwrite=True)
    csv = root / "comparison.csv"
    csv.write_text("a,b\n1,2\n")
    with pytest.raises(FolderError, match=rf"{csv} is not a comparison table written by ehfls_tune"):
        check_comparison_root(spec, root)
    (root / "study.json").write_text("{}")
    with pytest.raises(FolderError, match=r"holds the results of a single-controller study \(study.json\)"):
        check_comparison_root(spec, root)


def test_root_with_tables_but_no_comparison_csv_is_not_replaced(tmp_path, spec):
    (tmp_path / "comparison.md").write_text("# mine\n")
    with pytest.raises(FolderError, match=r"holds comparison.md but no comparison results"):
        check_comparison_root(spec, tmp_path)
    check_comparison_root(spec, tmp_path / "missing")  # nothing there yet: fine
