"""One factory for the small study document the tests write out: RASMC on one step scenario.

``study_doc(name, **overrides)`` returns a fresh dict (deep-copied, safe to mutate); every key
given replaces the default's whole entry.  ``k1_bar=…`` fixes k1_bar at that value instead of
tuning it (the two-gain study: h and c1).  Keep a test's specific values as overrides.
"""

from __future__ import annotations

import copy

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
