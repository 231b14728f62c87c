"""``calibrate`` as a function (calibration/workflow.py): a short open-loop log of a plant with
3× the nominal leakage is fitted, validated on a held-out log, reported, written as a plant
file and plotted; outputs that would replace the log are refused before any fitting."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ehfls_tune.calibration.plantfile import load_plant_file
from ehfls_tune.calibration.replay import replay
from ehfls_tune.calibration.workflow import format_text, run_calibration
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.safe_io import OutputError

TRUE = PAPER_PARAMETERS.scaled(leakage_m3_per_s_Pa=3.0)
LEAK = "leakage_m3_per_s_Pa"


def open_loop_log(path, seed: int, n: int = 1000):
    """A multisine valve input on the true plant, 20 N force noise (1 kHz)."""
    t = np.arange(n) * 1e-3
    rng = np.random.default_rng(seed)
    u = sum(0.3 * np.sin(2 * np.pi * f * t + rng.uniform(0, 2 * np.pi)) for f in (1, 7, 23, 61))
    y = replay(TRUE.vector(), u, np.zeros(3), 1e-3)[0, 0]
    pd.DataFrame({"time_s": t, "valve_input_V": u, "force_N": y + 20 * rng.standard_normal(n)}).to_csv(
        path, index=False
    )
    return path


def test_calibration_finds_the_leakage_validates_reports_and_writes(tmp_path):
    fit, held = open_loop_log(tmp_path / "fit.csv", 0), open_loop_log(tmp_path / "held.csv", 1)
    plant, png = tmp_path / "plant.yaml", tmp_path / "fit.png"
    result, log = run_calibration(fit, LEAK, validate_path=held, plant_out=plant, plot=png)
    lo, hi = result.ci95[LEAK]
    assert lo <= TRUE.leakage_m3_per_s_Pa <= hi
    assert result.estimates[LEAK] == pytest.approx(TRUE.leakage_m3_per_s_Pa, rel=0.01)
    assert result.validation["fit_percent"]["force_N"] > 95
    # the plant file carries the estimate and the log it came from
    doc = load_plant_file(plant).doc
    assert doc.provenance.log_sha256 == log.sha256
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = format_text(result, log)
    assert f"log         {fit}: 1000 samples, 0..0.999 s at 1000 Hz" in text
    row = next(line for line in text.splitlines() if line.strip().startswith(LEAK))
    assert f"{PAPER_PARAMETERS.leakage_m3_per_s_Pa:.5g}" in row and f"{result.estimates[LEAK]:.5g}" in row
    assert f"on {held}" in text  # the validation line names the held-out log


def test_outputs_that_would_replace_the_log_are_refused_before_fitting(tmp_path):
    fit = open_loop_log(tmp_path / "fit.csv", 0, n=200)
    before = fit.read_bytes()
    for flag, kw in (("--plant-out", {"plant_out": fit}), ("--plot", {"plot": fit})):
        with pytest.raises(
            OutputError, match=rf"{flag} '{fit}' is the log of this command; an input is never"
        ):
            run_calibration(fit, LEAK, **kw)
    assert fit.read_bytes() == before
    with pytest.raises(ValueError, match=r"--params: unknown parameter 'mass'; allowed: viscous_damping"):
        run_calibration(fit, "mass")
