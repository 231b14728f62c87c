"""Ctrl-C during a search: the first SIGINT finishes the current batch, the second abandons it
(:class:`Abandoned`).  SIGTERM (``kill``, a service manager stopping the job) is handled
exactly like SIGINT.  Outside the search loop (opening the study, the local phase, writing
the results folder) a signal is a plain ``KeyboardInterrupt`` (``cli.py``): the command says
where it stopped, never "interrupted twice".

:class:`StopFlag` is the SIGINT/SIGTERM handler the search loops poll; :func:`evaluate_abandonable`
runs a batch's evaluation in a helper thread so that the second SIGINT stops it at once.
"""

from __future__ import annotations

import signal
import threading

import numpy as np

from ...errors import Interrupted
from ..problem.tuning_problem import TuningProblem

__all__ = ["STOP_SIGNALS", "Abandoned", "StopFlag", "evaluate_abandonable"]

#: the signals a search treats as Ctrl-C
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Abandoned(Interrupted):
    """The second SIGINT/SIGTERM of a search: the batch in progress was abandoned (its trials
    are told FAIL).  A plain KeyboardInterrupt is a signal outside the search loop."""


class StopFlag:
    """First SIGINT or SIGTERM: finish the current batch, then stop.  Second: abandon the batch."""

    def __init__(self):
        self.requested = False
        self.abandon = False  # second SIGINT seen
        self.waiting = False  # main thread only waits for the evaluation: safe to raise at once
        self._old: dict = {}

    def _handler(self, signum, frame):
        if self.requested:
            self.abandon = True
            if self.waiting:  # never inside a storage call: no trial half-created
                raise Abandoned
            return
        self.requested = True

    def check(self):
        """Raise KeyboardInterrupt if a second SIGINT arrived (called between storage calls)."""
        if self.abandon:
            raise Abandoned

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._old = {s: signal.signal(s, self._handler) for s in STOP_SIGNALS}
        return self

    def __exit__(self, *exc):
        for s, old in self._old.items():
            signal.signal(s, old)
        self._old = {}


def evaluate_abandonable(problem: TuningProblem, X: np.ndarray, stop=None):
    """``problem.evaluate(X)`` in a helper thread while the main thread waits, so that a
    second Ctrl-C (raised by :class:`StopFlag` in the main thread) abandons the batch at
    once instead of after the compiled call returns."""
    if stop is None or threading.current_thread() is not threading.main_thread():
        return problem.evaluate(X)
    box: dict = {}

    def work():
        try:
            box["ev"] = problem.evaluate(X)
        except BaseException as exc:  # noqa: BLE001 - handed to the main thread
            box["exc"] = exc

    th = threading.Thread(target=work, name="ehfls-evaluate", daemon=True)
    stop.check()
    th.start()
    stop.waiting = True
    try:
        while th.is_alive():
            th.join(0.05)
    finally:
        stop.waiting = False
    stop.check()
    if "exc" in box:
        raise box["exc"]
    return box["ev"]
