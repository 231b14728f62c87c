"""The one progress bar of every search: total, rate and ETA, and the first-run compile notice.

A search reports finished trials with :meth:`SearchProgress.update`; the bar knows the
total from the start (tqdm's ETA).  While the compiled engine is being built — the first
run after an install or a model edit, about a minute, when nothing is finished yet — a
background thread shows ``compiling (first run only) 23 s`` once a second, so the run never
looks hung; the first finished trials replace the notice by the best value so far.
"""

from __future__ import annotations

import threading
import time

__all__ = ["SearchProgress", "run_interruptibly"]


class SearchProgress:
    """tqdm bar over ``total`` trials named ``desc``; ``compiling``: show the compile notice
    (elapsed seconds) until the first :meth:`update`.  ``enabled=False``: does nothing."""

    def __init__(self, total: int, desc: str, *, compiling: bool = False, enabled: bool = True):
        self.bar = None
        self._stop = threading.Event()
        self._thread = None
        if not enabled:
            return
        from tqdm import tqdm

        self.bar = tqdm(total=max(int(total), 0), unit="trial", desc=desc, dynamic_ncols=True)
        if compiling:
            self._t0 = time.monotonic()
            self._notice()
            self._thread = threading.Thread(target=self._tick, daemon=True)
            self._thread.start()

    @classmethod
    def compiled_for(
        cls, problem, todo: int, *, enabled: bool = True, desc: str | None = None
    ) -> SearchProgress:
        """The bar of a search of ``todo`` trials of ``problem`` (a :class:`~.problem.TuningProblem`),
        after compiling its kernels when this is the first run (notice shown meanwhile).
        Ctrl-C while compiling raises KeyboardInterrupt within a tenth of a second (no
        search handler yet; :func:`run_interruptibly`)."""
        from ...sim.engine import needs_compiling

        compiling = todo > 0 and needs_compiling(problem.controller)
        bar = cls(todo, desc or problem.spec.name, compiling=compiling, enabled=enabled and todo > 0)
        if compiling:
            try:
                run_interruptibly(problem.compile_ahead)
            except BaseException:
                bar.close()
                raise
        return bar

    def _notice(self) -> None:
        self.bar.set_postfix_str(f"compiling (first run only) {time.monotonic() - self._t0:.0f} s")

    def _tick(self) -> None:
        while not self._stop.wait(1.0):
            self._notice()

    def _end_notice(self) -> None:
        if self._thread is not None:
            self._stop.set()
            self._thread.join()
            self._thread = None

    @staticmethod
    def best_note(objective: str, best: float | None, n_evaluated: int) -> str:
        """The postfix of a search: the best feasible value so far, or that none is feasible."""
        if best is None:
            return f"no feasible trial yet ({n_evaluated} evaluated)"
        return f"best {objective}={best:.4g}"

    def update(self, n: int, best: str | None = None) -> None:
        """``n`` more trials finished; ``best``: the postfix (e.g. ``best rmse_mean=10.7``)."""
        if self.bar is None:
            return
        self._end_notice()
        self.bar.update(max(0, min(int(n), self.bar.total - self.bar.n)))
        self.bar.set_postfix_str(best or "")

    def close(self) -> None:
        self._end_notice()
        if self.bar is not None:
            self.bar.close()

    def __enter__(self) -> SearchProgress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def run_interruptibly(work) -> None:
    """Run ``work()`` in a daemon thread while the main thread waits in 0.1 s slices, so a
    Ctrl-C raises KeyboardInterrupt here at once even while LLVM compiles (a signal is only
    handled between bytecodes of the main thread, and one LLVM pass can take seconds);
    the abandoned thread ends with the process.  ``work``'s own exception is re-raised."""
    failure: list[BaseException] = []

    def target() -> None:
        try:
            work()
        except BaseException as exc:  # re-raised in the caller's thread
            failure.append(exc)

    thread = threading.Thread(target=target, name="ehfls-tune-compile", daemon=True)
    thread.start()
    while thread.is_alive():
        thread.join(0.1)
    if failure:
        raise failure[0]
