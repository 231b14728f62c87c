"""Tests for the RASMC stability matrix Q (docs/model.md §5) and its margin."""

from __future__ import annotations

import math
import time
from fractions import Fraction

import numpy as np
import pytest

from ehfls_tune.stability.q_lmi import QCertificate, q_margin_lmi
from ehfls_tune.stability.q_matrix import (
    positive_definite,
    positive_definite_sylvester,
    q_margin,
    q_matrix,
)

PAPER = dict(h=450.0, c1=8000.0, c2=10000.0, k1_bar=1000.0, k2_bar=1500.0)  # β = 500 not in Q


# ---------------------------------------------------------------- exact oracles
def _exact_q(h, c1, c2, k1, k2):
    """Q of the (binary-exact) float gains in exact rational arithmetic."""
    h, c1, c2, k1, k2 = map(Fraction, (h, c1, c2, k1, k2))
    half = Fraction(1, 2)
    return [
        [h * k1 * k1 + c1, h * k1 * k2 - half, h * k1],
        [h * k1 * k2 - half, h * k2 * k2 + c2, h * k2 - half],
        [h * k1, h * k2 - half, h],
    ]


def _exact_minors(a):
    d1 = a[0][0]
    d2 = a[0][0] * a[1][1] - a[0][1] * a[1][0]
    d3 = (
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
        - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
        + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    )
    return d1, d2, d3


def _exact_pd(*gains) -> bool:
    """Sylvester's criterion on the exact Q (independent of the module's formulas)."""
    return all(m > 0 for m in _exact_minors(_exact_q(*gains)))


def _exact_lambda_min(gains, lo, hi, iters=90) -> float:
    """Smallest root of det(Q − λI) in [lo, hi] by exact-rational bisection."""
    a = _exact_q(*gains)
    tr = a[0][0] + a[1][1] + a[2][2]
    m2 = (
        (a[0][0] * a[1][1] - a[0][1] ** 2)
        + (a[0][0] * a[2][2] - a[0][2] ** 2)
        + (a[1][1] * a[2][2] - a[1][2] ** 2)
    )
    det = _exact_minors(a)[2]

    def p(x):  # det(Q − x I)
        return -(x**3) + tr * x**2 - m2 * x + det

    lo, hi = Fraction(lo), Fraction(hi)
    assert p(lo) > 0 > p(hi), "bracket does not isolate the smallest root"
    for _ in range(iters):
        mid = (lo + hi) / 2
        if p(mid) > 0:
            lo = mid
        else:
            hi = mid
    return float((lo + hi) / 2)


# ---------------------------------------------------------------- the matrix
def test_q_matrix_entries_and_symmetry():
    h, c1, c2, k1, k2 = 3.0, 7.0, 11.0, 2.0, 5.0
    q = q_matrix(h, c1, c2, k1, k2)
    expected = np.array(
        [
            [3 * 4 + 7, 3 * 2 * 5 - 0.5, 3 * 2],
            [3 * 2 * 5 - 0.5, 3 * 25 + 11, 3 * 5 - 0.5],
            [3 * 2, 3 * 5 - 0.5, 3],
        ],
        dtype=float,
    )
    assert q.shape == (3, 3)
    assert q.dtype == np.float64
    np.testing.assert_array_equal(q, expected)
    np.testing.assert_array_equal(q, q.T)


def test_batch_broadcast_shapes_and_values():
    rng = np.random.default_rng(7)
    h = 10 ** rng.uniform(-2, 3, size=(4, 1))
    c1 = 10 ** rng.uniform(0, 5, size=(1, 5))
    c2 = 2.0e3  # scalar broadcasts
    k1 = 10 ** rng.uniform(-1, 4, size=(4, 5))
    k2 = 10 ** rng.uniform(-1, 4, size=(5,))
    q = q_matrix(h, c1, c2, k1, k2)
    assert q.shape == (4, 5, 3, 3)
    np.testing.assert_array_equal(q, np.swapaxes(q, -1, -2))
    m = q_margin(h, c1, c2, k1, k2)
    pd = positive_definite(h, c1, c2, k1, k2)
    syl = positive_definite_sylvester(h, c1, c2, k1, k2)
    assert m.shape == pd.shape == syl.shape == (4, 5)
    assert pd.dtype == np.bool_ and syl.dtype == np.bool_
    for i in range(4):
        for j in range(5):
            qij = q_matrix(h[i, 0], c1[0, j], c2, k1[i, j], k2[j])
            np.testing.assert_array_equal(q[i, j], qij)
            assert m[i, j] == pytest.approx(np.linalg.eigvalsh(qij)[0], rel=1e-12, abs=0)
    assert q_matrix(1, 2, 3, 4, 5).shape == (3, 3)
    assert q_margin(1, 2, 3, 4, 5).shape == ()
    with pytest.raises(ValueError):
        q_matrix(np.ones(3), np.ones(4), 1, 1, 1)


# ---------------------------------------------------------------- hand-made cases
def test_hand_pd_tridiagonal_closed_form():
    # k̄ = 0 ⇒ Q = tridiag(−1/2, 2, −1/2) (diagonally dominant), λ_k = 2 − cos(kπ/4)
    expected = 2.0 - math.cos(math.pi / 4)
    assert q_margin(2.0, 2.0, 2.0, 0.0, 0.0) == pytest.approx(expected, rel=1e-14)
    cert = q_margin_lmi(2.0, 2.0, 2.0, 0.0, 0.0)
    assert cert.status == "optimal" and cert.positive_definite
    assert cert.margin == pytest.approx(expected, rel=1e-9)
    assert positive_definite(2.0, 2.0, 2.0, 0.0, 0.0)
    assert positive_definite_sylvester(2.0, 2.0, 2.0, 0.0, 0.0)


def test_hand_pd_general_typed_matrix():
    # h=2, c1=3, c2=4, k̄1=0.5, k̄2=0.25, typed out by hand from the §5.4 formula
    typed = np.array([[3.5, -0.25, 1.0], [-0.25, 4.125, 0.0], [1.0, 0.0, 2.0]])
    np.testing.assert_array_equal(q_matrix(2.0, 3.0, 4.0, 0.5, 0.25), typed)
    expected = np.linalg.eigvalsh(typed)[0]
    assert expected > 1.0  # Gershgorin: ≥ 2 − 1 = 1
    assert q_margin(2.0, 3.0, 4.0, 0.5, 0.25) == pytest.approx(expected, rel=1e-14)
    cert = q_margin_lmi(2.0, 3.0, 4.0, 0.5, 0.25)
    assert cert.positive_definite and cert.margin == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize(
    "gains",
    [
        (0.0, 1.0, 1.0, 1.0, 1.0),  # h = 0: Q33 = 0 with Q23 = −1/2 ⇒ indefinite
        (0.0, 8000.0, 10000.0, 1000.0, 1500.0),
        (0.1, 0.1, 0.1, 0.0, 0.0),  # tridiag(−1/2, 0.1, −1/2): λ_min = 0.1 − √2/2
    ],
)
def test_indefinite_cases(gains):
    m = float(q_margin(*gains))
    assert m < 0
    assert not positive_definite(*gains)
    assert not positive_definite_sylvester(*gains)
    assert not _exact_pd(*gains)
    cert = q_margin_lmi(*gains)
    assert cert.margin <= 0 and not cert.positive_definite
    assert cert.margin == pytest.approx(m, rel=1e-8)
    if gains == (0.1, 0.1, 0.1, 0.0, 0.0):
        assert m == pytest.approx(0.1 - math.sqrt(0.5), rel=1e-13)


def test_positive_definite_delta_threshold():
    m = float(q_margin(2.0, 2.0, 2.0, 0.0, 0.0))
    assert positive_definite(2.0, 2.0, 2.0, 0.0, 0.0, delta=0.99 * m)
    assert not positive_definite(2.0, 2.0, 2.0, 0.0, 0.0, delta=1.01 * m)


# ---------------------------------------------------------------- paper gains
def test_paper_gains_margin():
    g = tuple(PAPER.values())
    exact = _exact_lambda_min(g, 1e-3, 1e-2)
    assert exact == pytest.approx(3.276606031709759e-3, rel=1e-12)
    m = float(q_margin(*g))
    assert m == pytest.approx(exact, rel=1e-9)  # observed 1.2e-11
    assert positive_definite(*g) and positive_definite_sylvester(*g) and _exact_pd(*g)
    cert = q_margin_lmi(*g)
    assert isinstance(cert, QCertificate)
    assert cert.solver == "CLARABEL" and cert.status == "optimal"
    assert cert.positive_definite
    assert cert.margin == pytest.approx(exact, rel=1e-9)
    assert cert.lmi_margin == pytest.approx(exact, rel=1e-3)  # raw congruent LMI
    assert cert.solve_time_s > 0


def test_paper_gains_direct_lmi_cannot_certify():
    # λ_min/max|Q| ≈ 3e-12 is below the direct LMI's resolution tol·s:
    # the raw value is badly off, the polish recovers it, but PD is not certified.
    g = tuple(PAPER.values())
    cert = q_margin_lmi(*g, formulation="direct")
    assert cert.status == "optimal"
    assert cert.scale == pytest.approx(450 * 1500**2 + 10000, rel=1e-15)
    assert abs(cert.lmi_margin - 3.2766e-3) > 0.1 * 3.2766e-3
    assert abs(cert.lmi_margin - 3.2766e-3) <= 10 * cert.tol * cert.scale
    assert cert.margin == pytest.approx(3.276606031709759e-3, rel=1e-6)
    assert not cert.positive_definite


# ---------------------------------------------------------------- random agreement
N_RANDOM = 1000


def _random_gains(n, seed=20240613):
    rng = np.random.default_rng(seed)

    def lu(lo, hi):
        return 10 ** rng.uniform(np.log10(lo), np.log10(hi), n)

    return lu(1e-2, 1e3), lu(1, 1e5), lu(1, 1e5), lu(1e-1, 1e4), lu(1e-1, 1e4)


def _eig_reference(gains):
    w = np.linalg.eigvalsh(q_matrix(*gains))
    return w[:, 0], np.abs(w[:, -1]) / np.abs(w[:, 0])


@pytest.mark.slow
def test_random_eig_vs_lmi_agreement():
    gains = _random_gains(N_RANDOM)
    m_eig = q_margin(*gains)
    lam, cond = _eig_reference(gains)
    np.testing.assert_array_equal(m_eig, lam)
    well = cond < 1e6

    # the sample must exercise both signs and the well-conditioned criterion
    assert 50 < np.sum(m_eig <= 0) < N_RANDOM - 50
    assert np.sum(well) > 100

    exact = np.array([_exact_pd(*g) for g in zip(*gains)])
    np.testing.assert_array_equal(m_eig > 0, exact)
    np.testing.assert_array_equal(positive_definite_sylvester(*gains), exact)

    t0 = time.perf_counter()
    certs = [q_margin_lmi(*g) for g in zip(*gains)]
    elapsed = time.perf_counter() - t0
    m_lmi = np.array([c.margin for c in certs])
    raw = np.array([c.lmi_margin for c in certs])
    optimal = np.array([c.status == "optimal" for c in certs])
    pd_lmi = np.array([c.positive_definite for c in certs])

    assert np.all(optimal[m_eig > 0])  # every admissible design is certified
    assert np.sum(~optimal) <= 5
    np.testing.assert_array_equal(np.sign(m_lmi), np.sign(m_eig))  # sign on all
    np.testing.assert_array_equal(np.sign(raw), np.sign(m_eig))  # even unpolished
    np.testing.assert_array_equal(pd_lmi, m_eig > 0)
    rel = np.abs(m_lmi - m_eig) / np.abs(m_eig)
    # 10× the observed errors (3.7e-11 and 2.5e-6 on this seeded sample with the locked
    # Clarabel): room for BLAS / platform rounding, yet an order-of-magnitude loss of accuracy
    # of the LMI path (its polish, its scaling) fails here
    assert rel[well].max() <= 4e-10, rel[well].max()
    assert rel.max() <= 3e-5, rel.max()
    print(
        f"\n{N_RANDOM} LMI solves: {elapsed:.2f} s; max rel err cond<1e6 "
        f"(n={well.sum()}): {rel[well].max():.2e}, all: {rel.max():.2e}"
    )


def test_random_direct_lmi_agrees_where_well_conditioned():
    gains = _random_gains(200, seed=99)
    m_eig, cond = _eig_reference(gains)
    certs = [q_margin_lmi(*g, formulation="direct") for g in zip(*gains)]
    m_lmi = np.array([c.margin for c in certs])
    pd_lmi = np.array([c.positive_definite for c in certs])
    well = cond < 1e6
    assert np.sum(well) > 20
    rel = np.abs(m_lmi[well] - m_eig[well]) / np.abs(m_eig[well])
    assert rel.max() <= 1e-6
    np.testing.assert_array_equal(np.sign(m_lmi[well]), np.sign(m_eig[well]))
    assert not np.any(pd_lmi & (m_eig <= 0))  # conservative: never a false PD
    assert np.all(pd_lmi[well & (m_eig > 0)])


# ---------------------------------------------------------------- input handling
@pytest.mark.parametrize("index,name", list(enumerate(["h", "c1", "c2", "k1_bar", "k2_bar"])))
@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf])
def test_bad_gain_raises_value_error_naming_it(index, name, bad):
    g = [1.0, 2.0, 3.0, 4.0, 5.0]
    g[index] = bad
    for fn in (q_matrix, q_margin, positive_definite, positive_definite_sylvester, q_margin_lmi):
        with pytest.raises(ValueError, match=rf"\b{name}\b"):
            fn(*g)


def test_lmi_rejects_batches_and_unknown_formulation():
    with pytest.raises(ValueError, match="scalar"):
        q_margin_lmi(np.array([1.0, 2.0]), 1.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="formulation"):
        q_margin_lmi(1.0, 1.0, 1.0, 1.0, 1.0, formulation="diag")


def test_solver_failure_gives_certificate_not_exception(monkeypatch):
    import cvxpy as cp

    def boom(self, *args, **kwargs):
        raise cp.error.SolverError("simulated failure")

    monkeypatch.setattr(cp.Problem, "solve", boom)
    cert = q_margin_lmi(**PAPER)
    assert not cert.positive_definite
    assert cert.status.startswith("solver_error") and "simulated failure" in cert.status
    assert math.isnan(cert.margin)


def test_non_optimal_status_is_not_pd(monkeypatch):
    import cvxpy as cp

    real_solve = cp.Problem.solve

    def inaccurate(self, *args, **kwargs):
        value = real_solve(self, *args, **kwargs)
        self._status = cp.OPTIMAL_INACCURATE  # a point, but not converged to tolerance
        return value

    monkeypatch.setattr(cp.Problem, "solve", inaccurate)
    cert = q_margin_lmi(**PAPER)
    assert cert.status == "optimal_inaccurate"
    assert cert.margin == pytest.approx(3.276606031709759e-3, rel=1e-6)  # value still reported
    assert not cert.positive_definite


def test_inconsistent_polish_is_flagged(monkeypatch):
    import ehfls_tune.stability.q_lmi as qm

    monkeypatch.setattr(qm, "_rayleigh_congruent", lambda *args: 1.0e3)
    cert = qm.q_margin_lmi(2.0, 2.0, 2.0, 0.0, 0.0)
    assert cert.status == "polish_mismatch"
    assert not cert.positive_definite
