"""Committed gain files on the loop as the rig runs it (issue 20's acceptance figures).

For every ``results/**/best.yaml`` (or the files given), simulate the gain file's own
recorded scenarios (its plants, references, disturbances) three ways:

* **ideal loop** — ideal sensors, no computation delay (what an idealised study scores);
* **rig loop** — rig sensors (noise, 16-bit force ADC) and the rig code's one sample of
  computation delay (docs/rig-code.md);
* **rig loop + 1** — the same with one more sample of delay (the default delay margin).

and print RMSE (mean over instances) and saturation (largest fraction of samples) of each,
the ratio rig/ideal and whether the run stayed bounded (no instance diverged).  The rig runs
are the simulator's engine, not the linearisation the certificate uses.

    .venv/bin/python benchmarks/rig_loop.py [FILE.yaml ...] [--json]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ehfls_tune.model.scenarios import RIG_DELAY_SAMPLES, build_instances  # noqa: E402
from ehfls_tune.rig.gainfile import load_gain_file  # noqa: E402
from ehfls_tune.sim.simulate import simulate  # noqa: E402

#: the loops each file is run on: (name, sensors, delay_samples)
LOOPS = (
    ("ideal", "ideal", 0),
    ("rig", "rig", RIG_DELAY_SAMPLES),
    ("rig+1", "rig", RIG_DELAY_SAMPLES + 1),
)


def loop_figures(path: str | Path) -> dict:
    """RMSE [N], worst saturation fraction and divergence of ``path``'s gains on each loop."""
    g = load_gain_file(path)
    prov = g.doc.provenance
    duration = prov.duration_s or 2.0
    base = [s.build(duration, Path(path).parent) for s in prov.scenarios]
    out = {"file": str(path), "controller": g.controller, "recorded_delay_samples": g.delay_samples}
    for name, sensors, k in LOOPS:
        scenarios = [dataclasses.replace(s, sensors=sensors, delay_samples=k) for s in base]
        inst = build_instances(scenarios, g.nominal)
        res = simulate(
            g.controller, g.gains, inst, options=g.options, nominal=g.nominal, n_sub=prov.n_sub or 10
        )
        out[name] = {
            "rmse_N": float(np.mean(res.rmse_N)),
            "saturation_fraction": float(np.max(res.saturation_fraction)),
            "bounded": bool(not np.any(res.diverged)),
        }
    out["rig_over_ideal"] = out["rig"]["rmse_N"] / out["ideal"]["rmse_N"]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", help="gain files (default: every results/**/best.yaml)")
    ap.add_argument("--json", action="store_true", help="one JSON object")
    args = ap.parse_args(argv)
    files = args.files or sorted(str(p.relative_to(ROOT)) for p in ROOT.glob("results/**/best.yaml"))
    rows = [loop_figures(ROOT / f if not Path(f).is_absolute() else f) for f in files]
    if args.json:
        print(json.dumps({"loops": [n for n, _, _ in LOOPS], "files": rows}))
        return 0
    print(
        f"{'gain file':48} {'ideal RMSE/sat':>16} {'rig RMSE/sat':>16} {'rig/ideal':>9} {'rig+1 RMSE/sat':>18}"
    )
    for r in rows:
        cells = [
            f"{r[n]['rmse_N']:8.1f} N/{100 * r[n]['saturation_fraction']:4.1f}%"
            + ("" if r[n]["bounded"] else " DIV")
            for n, _, _ in LOOPS
        ]
        f = Path(r["file"]).resolve()
        name = str(f.relative_to(ROOT)) if f.is_relative_to(ROOT) else str(f)
        print(f"{name:48} {cells[0]:>16} {cells[1]:>16} {r['rig_over_ideal']:9.2f} {cells[2]:>18}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
