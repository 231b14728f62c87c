"""Peak memory of `ehfls-tune simulate --trace` against the run length.

    python benchmarks/trace_memory.py [DURATION_S ...]     # default: 60 600

For each duration, three child processes side by side, each reporting its peak resident
set size (ru_maxrss): the simulation alone, the streamed trace (`simulate --trace`, time
chunks of 65 536 samples) and the previous in-memory path (whole trace array, a
DataFrame of it, one `to_csv`).  The streamed trace should stay near the simulation
alone, whatever the duration.  Measured on the shared 2-core dev box (PI paper gains):

    120 s: simulation 211 MB   streamed trace 261 MB   in-memory trace 247 MB   (CSV  22 MB)
    600 s: simulation 249 MB   streamed trace 310 MB   in-memory trace 382 MB   (CSV 109 MB)
   2400 s: simulation 443 MB   streamed trace 452 MB   in-memory trace 913 MB   (CSV 437 MB)

(the 2400 s row by /usr/bin/time -v; the streamed trace's own cost is one chunk of
65 536 samples and its CSV text, ~50 MB, independent of the duration).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

IN_MEMORY = """
import sys
from ehfls_tune.control import get_controller
from ehfls_tune.model.scenarios import Scenario
from ehfls_tune.sim.simulate import simulate
s = get_controller("pi")
r = simulate(s, s.resolve("paper", {}), Scenario(duration_s=float(sys.argv[1])),
             options=s.resolve_options("paper"), traces=True)
r.trace_frame().to_csv(sys.argv[2], index=False)
"""


def peak_mb(args: list[str]) -> float:
    """Peak RSS [MB] of one child process (its own rusage, from wait4)."""
    child = subprocess.Popen(args, stdout=subprocess.DEVNULL, env={**os.environ, "MPLBACKEND": "Agg"})
    _, status, usage = os.wait4(child.pid, 0)
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        raise RuntimeError(f"{args[:4]} … exited {child.returncode}")
    return usage.ru_maxrss / 1e3


def main(durations: list[float]) -> None:
    cli = [sys.executable, "-m", "ehfls_tune.cli", "simulate", "--controller", "pi", "--preset", "paper"]
    with tempfile.TemporaryDirectory() as tmp:
        csv = os.path.join(tmp, "t.csv")
        for d in durations:
            sim = peak_mb(cli + ["--duration", str(d)])
            streamed = peak_mb(cli + ["--duration", str(d), "--trace", csv, "--force"])  # replaces its own
            size = os.path.getsize(csv) / 1e6
            whole = peak_mb([sys.executable, "-c", IN_MEMORY, str(d), csv])
            print(
                f"{d:7g} s: simulation {sim:6.0f} MB   streamed trace {streamed:6.0f} MB   "
                f"in-memory trace {whole:6.0f} MB   (CSV {size:.0f} MB)"
            )


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]] or [60.0, 600.0])
