"""Cost and agreement of the batched sampled-data certificate against the per-gain path.

Timing mode (default): ``--batch N`` random gain sets of one controller (log-uniform in
the gain space's default bounds), each certified over the nominal plant + 16 vertices ×
3 operating forces.  The batched path (:func:`certificate_constraint`, one pass) is timed
as the best of ``--repeats`` calls after an untimed warm-up call (compilation or numba's
disk cache, thread pool); the per-gain reference (``reference=True``: CasADi Jacobians,
one point at a time) once, on the first ``--reference-sets`` sets, in the same run.
Agreement is checked on those sets: equal verdicts (g ≤ 0) and the largest relative
difference of the per-point spectral radii (points converged in both paths).

Agreement mode (``--agreement N``): N random gain sets per controller in four equal
groups — in the default bounds; 10⁴ beyond them (mostly saturated or unstable); with
the adaptive/integral/robust gains switched off (neutral and uncontrollable memories,
Newton iterations, steady-state errors); one gain set to 10^U(30, 300) (non-finite
Jacobians, ``equilibrium not found``) — each through both paths.

Usage (from the repository root)::

    python benchmarks/certificate.py --batch 64            # table
    python benchmarks/certificate.py --batch 256 --json    # one JSON object
    python benchmarks/certificate.py --agreement 1000      # PI, ABC, RASMC (slow: reference)
    python benchmarks/certificate.py --margins --json      # + ms_per_gain_set_margins
    python benchmarks/certificate.py --margins --delay-samples 1   # the rig loop's timing

With ``--margins`` the margins are also timed on certified gain sets (feasible trials of
results/quickstart: stable loops, where every margin is searched; random sets are mostly
unstable and cheap), ``ms_per_gain_set_margins_certified``.

The machine is shared: quote figures measured side by side in one run.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # `python benchmarks/certificate.py` from anywhere
    sys.path.insert(0, str(ROOT))

import numba  # noqa: E402

from ehfls_tune.control import get_controller  # noqa: E402
from ehfls_tune.model.parameters import PAPER_PARAMETERS  # noqa: E402
from ehfls_tune.stability import batch_certificate as bc  # noqa: E402
from ehfls_tune.stability.certificate import (  # noqa: E402
    gains_beyond_numeric_range,
    operating_forces_of,
    uncertainty_vertices,
)

#: gains switched off in the "zeroed" group (memories that the loop may not drive)
SWITCHABLE = {
    "pi": ("ki",),
    "abc": ("gamma2", "gamma4", "gamma5", "F1", "F2", "F3"),
    "rasmc": ("eps1", "eps2", "eps3", "beta", "phi"),
}
GROUPS = ("in_bounds", "wide", "zeroed", "extreme")


def random_gain_sets(
    controller: str, n: int, rng: np.random.Generator, group: str = "in_bounds"
) -> list[dict[str, float]]:
    """n random gain sets of one group (module docstring)."""
    spec = get_controller(controller)
    widen = 1e4 if group == "wide" else 1.0
    out = []
    for _ in range(n):
        g = {}
        for gs in spec.gains:
            lo, hi = gs.low / widen, gs.high * widen
            if gs.optional_default is not None and rng.random() < 0.5:
                g[gs.name] = gs.optional_default
                continue
            g[gs.name] = (
                float(np.exp(rng.uniform(np.log(lo), np.log(hi)))) if gs.log else float(rng.uniform(lo, hi))
            )
        if group == "zeroed":
            names = SWITCHABLE[controller]
            for name in names:
                if rng.random() < 0.6:
                    g[name] = 0.0
        elif group == "extreme":
            name = spec.gain_names[rng.integers(len(spec.gains))]
            g[name] = float(10.0 ** rng.uniform(30, 300))
        out.append(g)
    return out


def mixed_gain_sets(controller: str, n: int, seed: int = 0) -> list[dict[str, float]]:
    """n sets, the four groups in equal parts (the agreement check's population)."""
    rng = np.random.default_rng(seed)
    sizes = [n // len(GROUPS) + (i < n % len(GROUPS)) for i in range(len(GROUPS))]
    return [g for grp, k in zip(GROUPS, sizes) for g in random_gain_sets(controller, k, rng, grp)]


#: committed single-objective results whose feasible trials give certified gain sets
CERTIFIED_FROM = {"rasmc": "quickstart"}


def certified_gain_sets(controller: str, n: int, seed: int = 0) -> list[dict[str, float]]:
    """Up to n feasible gain sets (stable loops, margins met) from the committed results
    of :data:`CERTIFIED_FROM` (their trials.csv; fixed gains from best.yaml); [] if none."""
    study = CERTIFIED_FROM.get(controller)
    folder = ROOT / "results" / str(study)
    if study is None or not (folder / "trials.csv").is_file():
        return []
    import pandas as pd

    from ehfls_tune.rig.gainfile import load_gain_file

    df = pd.read_csv(folder / "trials.csv")
    df = df[df["feasible"] == True]  # noqa: E712  (a column of booleans)
    gains = load_gain_file(folder / "best.yaml").gains
    tuned = [name for name in gains if name in df.columns]
    rows = df.sample(min(n, len(df)), random_state=seed)
    return [{**gains, **{name: float(r[name]) for name in tuned}} for _, r in rows.iterrows()]


def compare(controller: str, gain_sets: list[dict[str, float]], chunk: int = 256) -> dict:
    """Both paths on ``gain_sets``: verdict agreement and per-point radius differences.

    Returns a dict: ``n``, ``verdicts_equal`` (all), ``verdict_mismatches`` (indices),
    ``max_rel_radius_diff`` (points converged in both paths, finite radii, gains within
    ``GAIN_RANGE_FACTOR`` × their bounds: beyond, round-off decides and the verdict is no),
    ``points_compared``, ``max_rel_radius_diff_rho_le_10`` / ``points_rho_le_10`` (the same
    where the reference ρ ≤ 10, the radii that decide verdicts),
    ``convergence_mismatches`` (points), ``certified`` (count),
    ``reference_s``, ``batched_s``."""
    t0 = time.perf_counter()
    g_b, rho_b, conv_b = [], [], []
    for i in range(0, len(gain_sets), chunk):
        part = gain_sets[i : i + chunk]
        g_b.append(bc.certificate_constraint(controller, part))
        pts = bc.certificate_points(controller, part, full_radius=False)
        rho_b.append(pts["rho"].reshape(len(part), -1))
        conv_b.append((pts["converged"] & pts["in_range"]).reshape(len(part), -1))
    batched_s = time.perf_counter() - t0
    g_b, rho_b, conv_b = np.concatenate(g_b), np.vstack(rho_b), np.vstack(conv_b)
    t0 = time.perf_counter()
    g_r = np.empty(len(gain_sets))
    rho_r = np.full(rho_b.shape, np.nan)
    conv_r = np.zeros(conv_b.shape, dtype=bool)
    for i, g in enumerate(gain_sets):  # what certificate_constraint(reference=True) does
        cert = bc._reference_or_none(controller, g, None, PAPER_PARAMETERS, False, {})
        g_r[i] = bc._constraint_value(cert, 1e-9, False, bool(gains_beyond_numeric_range(controller, g)))
        if cert is None:
            continue
        rho_r[i] = [p.spectral_radius for p in cert.points]
        conv_r[i] = [p.converged and p.jacobian_in_range for p in cert.points]
    reference_s = time.perf_counter() - t0
    meaningful = np.array([not gains_beyond_numeric_range(controller, g) for g in gain_sets])
    both = conv_b & conv_r & np.isfinite(rho_b) & np.isfinite(rho_r) & meaningful[:, None]
    with np.errstate(all="ignore"):
        rel = np.abs(rho_b - rho_r) / np.maximum(np.abs(rho_r), 1e-300)
    near = both & (np.abs(rho_r) <= 10.0)  # where the radius decides the verdict
    mism = np.flatnonzero((g_b <= 0) != (g_r <= 0))
    return dict(
        n=len(gain_sets),
        verdicts_equal=bool(mism.size == 0),
        verdict_mismatches=mism.tolist(),
        max_rel_radius_diff=float(rel[both].max()) if both.any() else 0.0,
        points_compared=int(both.sum()),
        max_rel_radius_diff_rho_le_10=float(rel[near].max()) if near.any() else 0.0,
        points_rho_le_10=int(near.sum()),
        convergence_mismatches=int(np.sum(conv_b != conv_r)),
        certified=int(np.sum(g_r <= 0)),
        reference_s=reference_s,
        batched_s=batched_s,
    )


def _best_of(repeats: int, call) -> float:
    """Best wall time [s] of ``repeats`` calls after one untimed warm-up call."""
    call()
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        call()
        best = min(best, time.perf_counter() - t0)
    return best


def timing(
    controller: str,
    batch: int,
    repeats: int,
    n_reference: int,
    seed: int,
    margins: bool = False,
    delay_samples: int = 0,
) -> dict:
    sets = random_gain_sets(controller, batch, np.random.default_rng(seed))
    best = _best_of(repeats, lambda: bc.certificate_constraint(controller, sets, delay_samples=delay_samples))
    extra = {}
    if margins:  # the full margin set (radius included), side by side with the radius alone
        from ehfls_tune.stability.margins import loop_margins

        t_m = _best_of(repeats, lambda: loop_margins(controller, sets, delay_samples=delay_samples))
        extra = dict(ms_per_gain_set_margins=1e3 * t_m / batch)
        certified = certified_gain_sets(controller, batch, seed)
        if certified:  # random sets are mostly unstable (cheap); these are what a search polishes
            t_c = _best_of(repeats, lambda: loop_margins(controller, certified, delay_samples=delay_samples))
            extra.update(ms_per_gain_set_margins_certified=1e3 * t_c / len(certified))
    ref_sets = sets[: max(1, min(n_reference, batch))]
    bc.certificate_constraint(controller, ref_sets[:1], reference=True)  # CasADi build
    t0 = time.perf_counter()
    bc.certificate_constraint(controller, ref_sets, reference=True)
    ref = (time.perf_counter() - t0) / len(ref_sets)
    agree = compare(controller, ref_sets)
    n_points = len(uncertainty_vertices()) * len(operating_forces_of())
    return dict(
        batch=batch,
        ms_per_gain_set=1e3 * best / batch,
        ms_per_gain_set_reference=1e3 * ref,
        verdicts_equal=agree["verdicts_equal"],
        max_rel_radius_diff=agree["max_rel_radius_diff"],
        controller=controller,
        points_per_gain_set=n_points,
        speedup=ref / (best / batch),
        n_reference=len(ref_sets),
        threads=numba.get_num_threads(),
        delay_samples=delay_samples,
        **extra,
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--batch", type=int, default=64, help="gain sets per batched call")
    ap.add_argument("--controller", default="rasmc", choices=("pi", "abc", "rasmc"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--reference-sets", type=int, default=64, help="gain sets timed through the per-gain path (≤ batch)"
    )
    ap.add_argument(
        "--agreement",
        type=int,
        default=0,
        metavar="N",
        help="check N random sets per controller instead of timing",
    )
    ap.add_argument("--controllers", nargs="+", default=["pi", "abc", "rasmc"])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument(
        "--margins", action="store_true", help="also time the full margin set (ms_per_gain_set_margins)"
    )
    ap.add_argument("--delay-samples", type=int, default=0, help="samples of computation delay (0..4)")
    a = ap.parse_args(argv)
    if a.batch < 1 or a.repeats < 1 or a.agreement < 0:
        ap.error("--batch and --repeats must be >= 1, --agreement >= 0")
    if a.agreement:
        out = {c: compare(c, mixed_gain_sets(c, a.agreement, a.seed)) for c in a.controllers}
        if a.json:
            print(json.dumps(out))
        else:
            for c, r in out.items():
                print(
                    f"{c:6s} {r['n']} sets ({r['certified']} certified): verdicts "
                    f"{'equal' if r['verdicts_equal'] else 'DIFFER at ' + str(r['verdict_mismatches'][:10])}"
                    f", max rel radius diff {r['max_rel_radius_diff']:.2e} over "
                    f"{r['points_compared']} points ({r['max_rel_radius_diff_rho_le_10']:.2e} over the "
                    f"{r['points_rho_le_10']} with rho <= 10), {r['convergence_mismatches']} convergence "
                    f"mismatches; batched {r['batched_s']:.1f} s, reference {r['reference_s']:.1f} s"
                )
        ok = all(r["verdicts_equal"] and r["max_rel_radius_diff"] <= 1e-6 for r in out.values())
        return 0 if ok else 1
    r = timing(a.controller, a.batch, a.repeats, a.reference_sets, a.seed, a.margins, a.delay_samples)
    if a.json:
        print(json.dumps(r))
    else:
        print(
            f"{r['controller']}, {r['points_per_gain_set']} points per gain set "
            f"(17 plants x 3 forces), {r['threads']} numba threads"
        )
        print(f"  batched   (batch {r['batch']:4d}): {r['ms_per_gain_set']:9.3f} ms per gain set")
        if "ms_per_gain_set_margins" in r:
            print(
                f"  margins   (batch {r['batch']:4d}): {r['ms_per_gain_set_margins']:9.3f} ms per gain set "
                "(gain, phase, delay margin and radius)"
            )
        if "ms_per_gain_set_margins_certified" in r:
            print(
                f"  margins, certified sets:  {r['ms_per_gain_set_margins_certified']:9.3f} ms per gain set "
                "(feasible trials of a committed study)"
            )
        print(
            f"  per-gain reference ({r['n_reference']} sets): {r['ms_per_gain_set_reference']:9.3f} "
            f"ms per gain set  (x{r['speedup']:.0f})"
        )
        print(f"  verdicts equal: {r['verdicts_equal']}, max rel radius diff {r['max_rel_radius_diff']:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
