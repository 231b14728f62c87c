"""One factory for the small study document the tests write out: RASMC on one step scenario.

``study_doc(name, **overrides)`` returns a fresh dict (deep-copied, safe to mutate); every key
given replaces the default's whole entry.  ``k1_bar=…`` fixes k1_bar at that value instead of
tuning it (the two-gain study: h and c1).  Keep a test's specific values as overrides.
"""

from __future__ import annotations

import copy

import yaml

#: the tuned gains of the small study (log scale: the study file's default)
TUNE = {
    "h": {"low": 1, "high": 300},
    "c1": {"low": 30, "high": 1000},
    "k1_bar": {"low": 1e3, "high": 1e6},
}
#: the fixed gains (k1_bar joins them when it is not tuned)
FIXED = {"beta": 1.0, "c2": 300.0, "k2_bar": 300.0, "eps1": 0.0, "eps2": 0.0, "eps3": 0.0}

STUDY = {
    "controller": "rasmc",
    "tune": TUNE,
    "fixed": FIXED,
    "scenarios": [{"disturbance": "step"}],
    "duration_s": 0.3,
    "objectives": [{"metric": "rmse"}],
}


def study_doc(name: str = "tiny", *, k1_bar: float | None = None, **overrides) -> dict:
    """The small study named ``name``, with ``overrides`` replacing whole entries."""
    doc = copy.deepcopy({"name": name, **STUDY})
    if k1_bar is not None:
        del doc["tune"]["k1_bar"]
        doc["fixed"]["k1_bar"] = k1_bar
    doc.update(copy.deepcopy(overrides))
    return doc


#: the tuning tests' two-scenario study (TPE, 8 trials in batches of 4)
TINY = study_doc(
    "tiny",
    margins="none",  # tiny budgets: no default margin requirements (tests/stability/test_margins.py)
    scenarios=[{"disturbance": "step"}, {"disturbance": "random", "reference": "multisine"}],
    duration_s=0.5,
    objectives=[{"metric": "rmse", "aggregate": "mean"}],
    constraints=[{"type": "saturation_fraction", "max": 0.2}],
    optimizer={"sampler": "tpe", "n_trials": 8, "batch_size": 4, "seed": 3},
)


def study_file(tmp_path, name, n_trials, sampler=None):
    doc = study_doc(
        name,
        k1_bar=9e4,
        margins="none",  # tiny budgets: no default margin requirements
        optimizer={"n_trials": n_trials, "seed": 0, **({"sampler": sampler} if sampler else {})},
    )
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def stored_numbers(url, name):
    """Every trial row's number, read with SQL (Optuna's reader folds rows sharing a number)."""
    from sqlalchemy import text

    from ehfls_tune.tuning.store.storage import make_storage

    with make_storage(url).engine.connect() as c:
        rows = c.execute(
            text(
                "SELECT t.number FROM trials t JOIN studies s ON s.study_id = t.study_id "
                "WHERE s.study_name = :n"
            ),
            {"n": name},
        )
        return sorted(r[0] for r in rows)
