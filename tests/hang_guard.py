"""A case that hangs fails instead: :func:`time_limit` raises ``TimeoutError`` after
``seconds`` (SIGALRM; main thread only).  Shared by the bad-input and fuzz suites."""

from __future__ import annotations

import signal
from contextlib import contextmanager


@contextmanager
def time_limit(seconds: int):
    def fail(*_):
        raise TimeoutError(f"case took more than {seconds} s (a hang)")

    old = signal.signal(signal.SIGALRM, fail)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
