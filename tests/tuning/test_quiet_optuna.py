"""A study run through the toolkit shows none of the Optuna warnings it handles itself,
logs no line per trial, and leaves Optuna's log level and the warning filters as it found them."""

from __future__ import annotations

import logging
import shutil
import warnings
from pathlib import Path

import optuna

from ehfls_tune.app.run import run_study
from ehfls_tune.tuning.store.quiet import quiet_optuna

DATA = Path(__file__).resolve().parents[1] / "data" / "studies"


class _Records(logging.Handler):
    def __init__(self):
        super().__init__(logging.DEBUG)
        self.records: list[logging.LogRecord] = []

    def emit(self, record):
        self.records.append(record)


def test_a_run_is_quiet_and_restores_the_callers_settings(tmp_path):
    shutil.copy(DATA / "tiny_step.yaml", tmp_path / "tiny_step.yaml")
    # a first run imports what the run imports lazily (SciPy, CasADi add filters of their own)
    run_study(tmp_path / "tiny_step.yaml", n_trials=2, results_root=tmp_path / "warm", progress=False)
    optuna_logger = logging.getLogger("optuna")  # Optuna's root logger does not propagate
    records = _Records()
    optuna_logger.addHandler(records)
    optuna.logging.set_verbosity(optuna.logging.INFO)
    try:
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            filters = list(warnings.filters)
            run_study(tmp_path / "tiny_step.yaml", n_trials=6, results_root=tmp_path / "res", progress=False)
            assert warnings.filters == filters
        assert optuna.logging.get_verbosity() == optuna.logging.INFO
    finally:
        optuna_logger.removeHandler(records)
        optuna.logging.set_verbosity(optuna.logging.WARNING)
    handled = [
        w
        for w in seen
        if isinstance(w.message, optuna.exceptions.ExperimentalWarning)
        or "Heartbeat of storage" in str(w.message)
        or "CmaEsSampler will not use" in str(w.message)
    ]
    assert not handled, [str(w.message) for w in handled]
    assert not [r.getMessage() for r in records.records if r.levelno < logging.WARNING]


def test_quiet_optuna_nests_and_restores_on_error():
    before = optuna.logging.get_verbosity()
    try:
        with quiet_optuna():
            with quiet_optuna():
                assert optuna.logging.get_verbosity() >= optuna.logging.WARNING
            raise KeyError("x")
    except KeyError:
        pass
    assert optuna.logging.get_verbosity() == before
