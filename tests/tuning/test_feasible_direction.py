"""The feasible-direction walk of the default search's polish (tuning/search/feasible_direction.py):
it walks along a curved active constraint to the constrained optimum (KKT point), where the
search's Nelder–Mead stalls on the same budget; it survives diverged (NaN) points; it stops
at a constrained optimum without moving."""

from __future__ import annotations

import numpy as np

from ehfls_tune.tuning.problem.constraints import violation
from ehfls_tune.tuning.search import feasible_direction
from ehfls_tune.tuning.search.cmaes_search import nelder_mead, scalar_key

# minimise f = −x0 − ½ x1 in the unit box inside the circle of radius 0.4 about (½, ½):
# the optimum is on the circle, in the direction of −∇f = (1, ½)
CENTRE, RADIUS, DOWN = np.array([0.5, 0.5]), 0.4, np.array([1.0, 0.5])
OPTIMUM = CENTRE + RADIUS * DOWN / np.linalg.norm(DOWN)


def circle(U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    U = np.atleast_2d(U)
    F = -U @ DOWN
    G = np.column_stack([np.sum((U - CENTRE) ** 2, axis=1) - RADIUS**2, np.full(len(U), -0.5)])
    return F, G


def drive(gen, fun, budget: int = 10_000):
    """Run a point-batch generator on ``fun``; every evaluated point, in order."""
    seen_U, seen_F, seen_G = [], [], []
    try:
        request = next(gen)
        while sum(map(len, seen_U)) < budget:
            F, G = fun(request)
            seen_U.append(np.atleast_2d(request))
            seen_F.append(F)
            seen_G.append(G)
            request = gen.send((F, G))
    except StopIteration:
        pass
    return np.vstack(seen_U), np.concatenate(seen_F), np.vstack(seen_G)


def best_feasible(U, F, G):
    ok = violation(G) == 0
    k = int(np.argmin(np.where(ok, F, np.inf)))
    return U[k], F[k]


def test_the_walk_follows_a_curved_active_constraint_to_the_optimum():
    x0 = np.array([0.3, 0.7])
    F0, G0 = circle(x0)
    U, F, G = drive(feasible_direction.walk(x0, F0[0], G0[0]), circle)
    x, f = best_feasible(U, F, G)
    assert np.linalg.norm(x - OPTIMUM) < 1e-2, (x, OPTIMUM)
    assert f - circle(OPTIMUM)[0][0] < 1e-3
    assert len(U) < 600  # it ends by itself (trust radius below STEP_MIN or a stall)

    # the search's Nelder–Mead (infeasible points ranked above every feasible one) on the
    # same budget from the same start stays farther from the optimum
    gen = nelder_mead(np.vstack([x0, x0 + [0.05, 0.0], x0 + [0.0, 0.05]]), xatol=1e-9)
    points, request = [], next(gen)
    try:
        while sum(map(len, points)) < len(U):
            points.append(request)
            Fp, Gp = circle(request)
            request = gen.send(np.array([scalar_key(a, b) for a, b in zip(Fp, Gp)]))
    except StopIteration:
        pass
    Un = np.vstack(points)
    xn, _ = best_feasible(Un, *circle(Un))
    assert np.linalg.norm(xn - OPTIMUM) > 5 * np.linalg.norm(x - OPTIMUM)


def test_every_batch_fills_the_box_and_a_diverged_region_is_only_avoided():
    def with_divergence(P):
        F, G = circle(P)
        bad = np.atleast_2d(P)[:, 0] > 0.85  # "diverged": no objective, NaN constraint values
        F[bad] = np.nan
        G[bad] = np.nan
        G[bad, 1] = 0.5
        return F, G

    x0 = np.array([0.3, 0.7])
    F0, G0 = circle(x0)
    U, F, G = drive(feasible_direction.walk(x0, F0[0], G0[0]), with_divergence)
    assert np.all((U >= 0) & (U <= 1))
    x, f = best_feasible(U, F, G)
    assert np.isfinite(f) and x[0] <= 0.85 and f < F0[0] - 0.2


def test_at_the_constrained_optimum_the_walk_stops_without_moving():
    x0 = OPTIMUM - 1e-6 * DOWN  # just inside
    F0, G0 = circle(x0)
    U, F, G = drive(feasible_direction.walk(x0, F0[0], G0[0]), circle)
    assert best_feasible(U, F, G)[1] >= F0[0] - 1e-3
    assert len(U) < 400
