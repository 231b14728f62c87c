"""The trial budget of a study shared by several workers: complete trials, and claims on the
remaining slots that never overshoot the total."""

from __future__ import annotations

import optuna
from optuna.trial import TrialState

from .storage import with_retries


def n_complete(study: optuna.Study) -> int:
    """Number of COMPLETE trials in the study (every worker's)."""
    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))


def claim_budget(study: optuna.Study, asked: list[optuna.Trial], n_trials: int) -> list[optuna.Trial]:
    """Keep the asked trials that fit in the budget; fail the surplus.

    Trial numbers are assigned atomically and increase, and an earlier trial can only
    leave the RUNNING/COMPLETE set (by failing), never join it.  So a trial whose earlier
    COMPLETE or RUNNING trials already fill the budget can never be needed: several
    workers racing for the last slots can never overshoot the total.
    """
    trials = with_retries(lambda: study.get_trials(deepcopy=False), "read the trials")
    live = sorted(t.number for t in trials if t.state in (TrialState.COMPLETE, TrialState.RUNNING))
    keep = []
    for t in asked:
        before = sum(1 for n in live if n < t.number)
        if before >= n_trials:
            with_retries(lambda t=t: t.set_user_attr("surplus", "budget filled by other workers"), "tell")
            with_retries(lambda t=t: study.tell(t, state=TrialState.FAIL), "tell")
        else:
            keep.append(t)
    return keep
