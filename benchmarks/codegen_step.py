"""Cost of one sample of the generated rig controller code, in nanoseconds per step.

For each controller (PI, scaled ABC, printed ABC, RASMC) the C code of
``ehfls-tune codegen`` is compiled together with a small driver that replays the
measurements of a real simulator run (multisine reference, random disturbance, rig
sensors; committed tuned gains where they exist, else the test gains of
tests/conftest.py) through ``ehfls_<c>_step``, memory chained from sample to sample as on
the rig.  The driver times ``--reps`` passes over the 2000 samples with
``clock_gettime(CLOCK_MONOTONIC)`` and prints the best pass; a checksum of the commands
keeps the compiler from dropping the work.  The rig has 1 ms (1e6 ns) per sample.

Usage (from the repository root)::

    python benchmarks/codegen_step.py                    # -O2, as built by the loop tests
    python benchmarks/codegen_step.py --cflags="-O3 -march=native" --reps 50
    python benchmarks/codegen_step.py --json
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from ehfls_tune.codegen import interface as itf  # noqa: E402
from ehfls_tune.codegen import write_code  # noqa: E402
from ehfls_tune.codegen.loop import compiler, trace_measurements  # noqa: E402
from ehfls_tune.control import get_controller  # noqa: E402
from ehfls_tune.model.parameters import PAPER_PARAMETERS  # noqa: E402
from ehfls_tune.model.scenarios import Scenario, build_instances  # noqa: E402
from ehfls_tune.rig.gainfile import load_gain_file  # noqa: E402
from ehfls_tune.sim.simulate import simulate  # noqa: E402

VARIANTS = [
    ("pi", {}, "results/compare_controllers/pi/best.yaml"),
    ("abc", {}, "results/compare_controllers/abc/best.yaml"),
    ("abc", {"scaling": "paper"}, None),
    ("rasmc", {}, "results/rasmc_step/best.yaml"),
]
#: used where no committed gain file applies (the printed ABC design runs only briefly)
FALLBACK = {
    "abc": dict(k1=300.0, k2=300.0, k3=300.0, gamma2=0.0, gamma4=0.0, gamma5=0.0, F1=0.0, F2=0.0, F3=0.0)
}

DRIVER = r"""#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "ehfls_@C@.h"
static const double INPUTS[@N@][9] = {
@ROWS@
};
static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e9 * (double)t.tv_sec + (double)t.tv_nsec;
}
int main(void) {
    const ehfls_@C@_gains_t gains = {@GAINS@};
    const ehfls_@C@_model_t model = {@MODEL@};
    ehfls_@C@_memory_t mem;
    ehfls_@C@_input_t in;
    ehfls_@C@_output_t out;
    volatile double sink = 0.0;
    double best = 1e300, sum = 0.0;
    int r, k, faults = 0;
    for (r = 0; r < @REPS@; ++r) {
        double t0, t1;
        ehfls_@C@_init(&model, &mem);
        t0 = now_ns();
        for (k = 0; k < @N@; ++k) {
            in.force = INPUTS[k][0]; in.velocity = INPUTS[k][1]; in.pressure = INPUTS[k][2];
            in.dist_velocity = INPUTS[k][3]; in.dist_accel = INPUTS[k][4];
            in.ref = INPUTS[k][5]; in.ref_d1 = INPUTS[k][6]; in.ref_d2 = INPUTS[k][7];
            in.ref_d3 = INPUTS[k][8];
            faults += ehfls_@C@_step(&gains, &model, &mem, &in, &out, &mem);
            sum += out.valve;
        }
        t1 = now_ns();
        if (t1 - t0 < best) best = t1 - t0;
    }
    sink = sum;
    printf("%.3f %d %.17g\n", best / @N@, faults, (double)sink);
    return 0;
}
"""


def _gains(controller: str, path: str | None) -> dict[str, float]:
    if path is not None and (ROOT / path).is_file():
        return load_gain_file(ROOT / path).gains
    return get_controller(controller).resolve(None, FALLBACK.get(controller, {}))


def bench(controller: str, options: dict, gains: dict, cflags: list[str], reps: int, work: Path) -> dict:
    code, _ = write_code(controller, options, work)
    inst = build_instances([Scenario("multisine", "random", "rig")], PAPER_PARAMETERS)
    res = simulate(controller, gains, inst, options=options, traces=True)
    meas = trace_measurements(inst, res.traces[0, 0])
    ref = inst.reference[0]
    n = int((~(meas != meas).any(axis=1)).sum())  # samples before any divergence
    rows = ",\n".join("{" + ", ".join(repr(float(v)) for v in (*meas[k], *ref[:, k])) + "}" for k in range(n))
    model = itf.model_values(PAPER_PARAMETERS)
    src = (
        DRIVER.replace("@C@", controller)
        .replace("@N@", str(n))
        .replace("@ROWS@", rows)
        .replace("@REPS@", str(reps))
        .replace("@GAINS@", ", ".join(repr(gains[f.name]) for f in itf.gain_fields(controller)))
        .replace("@MODEL@", ", ".join(repr(model[f.name]) for f in itf.MODEL_FIELDS))
    )
    drv = work / f"bench_{controller}.c"
    drv.write_text(src)
    exe = work / f"bench_{controller}"
    subprocess.run(
        [
            compiler(),
            "-std=c99",
            *cflags,
            "-I",
            str(work),
            str(drv),
            str(work / code.source_name),
            "-o",
            str(exe),
            "-lm",
        ],
        check=True,
    )
    ns, faults, _ = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    return {
        "controller": controller,
        "options": options,
        "instructions": code.n_instructions,
        "samples": n,
        "ns_per_step": float(ns),
        "faults": int(faults),
        "share_of_1ms": float(ns) / 1e6,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cflags", default="-O2 -ffp-contract=off", help="compiler flags (default: %(default)s)")
    ap.add_argument("--reps", type=int, default=20, help="timed passes over the run (best is kept)")
    ap.add_argument("--json", action="store_true", help="one JSON list on stdout")
    a = ap.parse_args(argv)
    if compiler() is None:
        print("codegen_step: no C compiler (gcc/cc) on PATH", file=sys.stderr)
        return 2
    rows = []
    with tempfile.TemporaryDirectory(prefix="ehfls_codegen_bench_") as tmp:
        for controller, options, path in VARIANTS:
            d = Path(tmp) / (controller + "".join(options.values()))
            d.mkdir()
            rows.append(
                bench(controller, options, _gains(controller, path), shlex.split(a.cflags), a.reps, d)
            )
    if a.json:
        print(json.dumps(rows))
        return 0
    print(f"generated step, {compiler()} -std=c99 {a.cflags}, best of {a.reps} passes")
    print(f"{'controller':<22} {'SX instr.':>9} {'samples':>7} {'ns/step':>9} {'of 1 ms':>9}")
    for r in rows:
        name = r["controller"] + "".join(f" {k}={v}" for k, v in r["options"].items())
        print(
            f"{name:<22} {r['instructions']:>9} {r['samples']:>7} {r['ns_per_step']:>9.1f} "
            f"{100 * r['share_of_1ms']:>8.4f}%"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
