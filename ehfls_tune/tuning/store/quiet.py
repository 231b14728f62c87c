"""Optuna's log level and the Optuna warnings the toolkit handles itself, for a block only.

Importing the toolkit changes neither; the study entry points run inside
:func:`quiet_optuna` and restore the caller's settings when they return.
"""

from __future__ import annotations

import contextlib
import warnings

import optuna

__all__ = ["HANDLED_WARNINGS", "quiet_optuna"]

#: warnings about things the toolkit does on purpose (message regex, category)
HANDLED_WARNINGS = (
    # heartbeats are recorded around each ask/tell batch (study._Heartbeat), not by Study.optimize
    ("Heartbeat of storage is supposed to be used with Study.optimize", Warning),
    # heartbeat_interval and friends: experimental arguments, used knowingly
    ("", optuna.exceptions.ExperimentalWarning),
    # constraints are stored for every sampler (results, dashboards); Optuna's CMA-ES sees the penalty
    ("Constraints have been set, but CmaEsSampler will not use them", Warning),
)


@contextlib.contextmanager
def quiet_optuna():
    """Optuna at WARNING level or quieter (no line per trial) and :data:`HANDLED_WARNINGS`
    ignored inside the ``with`` block or the decorated function; both restored afterwards."""
    previous = optuna.logging.get_verbosity()
    optuna.logging.set_verbosity(max(previous, optuna.logging.WARNING))
    try:
        with warnings.catch_warnings():
            for message, category in HANDLED_WARNINGS:
                warnings.filterwarnings("ignore", message=message, category=category)
            yield
    finally:
        optuna.logging.set_verbosity(previous)
