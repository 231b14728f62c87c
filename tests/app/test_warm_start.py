"""A study's warm start (app/warm_start.py): the tuned gains of a results folder's best.yaml
(the committed tests/data/results/tiny_step), and one-line refusals naming the study file
and the key."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from ehfls_tune.app.warm_start import load_warm_start
from ehfls_tune.tuning.spec.study_file import StudyError, StudySpec
from studies import study_doc

RESULTS = Path(__file__).resolve().parents[1] / "data" / "results"
PI_TUNE = {"kp": {"low": 1e-7, "high": 1e-2}, "ki": {"low": 1e-9, "high": 1e-2}}


def pi_spec(warm_start, controller="pi") -> StudySpec:
    if controller == "pi":
        doc = study_doc("w", controller="pi", tune=PI_TUNE, fixed={}, margins="none")
    else:
        doc = study_doc("w", margins="none")
    doc["optimizer"] = {"sampler": "ipop-cmaes", "warm_start": warm_start}
    return StudySpec.model_validate(doc)


def test_warm_start_from_a_results_folder_is_its_best_yaml():
    best = yaml.safe_load((RESULTS / "tiny_step/best.yaml").read_text())
    got = load_warm_start(pi_spec("tiny_step"), RESULTS, "w.yaml")
    assert got == {n: best["gains"][n]["value"] for n in ("kp", "ki")}
    assert load_warm_start(pi_spec("tiny_step/best.yaml"), RESULTS) == got
    no_warm = study_doc("w", controller="pi", tune=PI_TUNE, fixed={}, margins="none")
    assert load_warm_start(StudySpec.model_validate(no_warm), RESULTS) is None


def test_refusals_name_the_study_file_and_the_key(tmp_path):
    with pytest.raises(StudyError, match=r"^w\.yaml: optimizer\.warm_start: .*none\.yaml does not exist"):
        load_warm_start(pi_spec("none.yaml"), tmp_path, "w.yaml")
    (tmp_path / "empty").mkdir()
    with pytest.raises(
        StudyError, match=r"w\.yaml: optimizer\.warm_start: .*empty is a folder without best\.yaml"
    ):
        load_warm_start(pi_spec("empty"), tmp_path, "w.yaml")
    with pytest.raises(StudyError, match=r"tiny_step/best\.yaml holds pi gains; the study tunes rasmc"):
        load_warm_start(pi_spec("tiny_step", controller="rasmc"), RESULTS, "w.yaml")
    edited = tmp_path / "g.yaml"
    shutil.copy(RESULTS / "tiny_step/best.yaml", edited)
    edited.write_text(edited.read_text().replace("value: 1.6644897023153722e-05", "value: 2e-05"))
    with pytest.raises(StudyError, match=r"w\.yaml: optimizer\.warm_start: .*checksum mismatch"):
        load_warm_start(pi_spec("g.yaml"), tmp_path, "w.yaml")
