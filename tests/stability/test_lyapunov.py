"""The common quadratic Lyapunov LMI (stability/lyapunov.py) on matrix sets whose answer is
known: contractions sharing P = I, and two nilpotent matrices whose switched product grows."""

from __future__ import annotations

import numpy as np
import pytest

from ehfls_tune.stability.lyapunov import balance, solve_common_lyapunov


def rotation(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def spectral_radius(a: np.ndarray) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(a))))


def test_scaled_rotations_share_the_identity_and_the_rate_is_their_largest_radius():
    """ρ_i R(φ_i): AᵢᵀIAᵢ = ρ_i² I, so P = I gives the rate max ρ_i, and no P can do better
    (ρ is bounded below by every spectral radius)."""
    mats = [0.6 * rotation(0.3), 0.8 * rotation(1.1), 0.7 * rotation(-0.5)]
    lo = max(spectral_radius(a) for a in mats)
    assert lo == pytest.approx(0.8)
    rho, status, _, solves = solve_common_lyapunov(mats, lo, None)
    assert status == "optimal" and 1 <= solves <= 10
    assert lo - 1e-6 <= rho < 0.8 * 1.05 < 1.0
    # one test at a given ρ: the verified rate of the P found is within it
    rho_at, status_at, _, one = solve_common_lyapunov(mats, lo, 0.95)
    assert status_at == "optimal" and one == 1 and rho_at is not None and rho_at <= 0.95 + 1e-6


def test_no_common_function_when_switching_grows():
    """A1 = [[0, a], [0, 0]], A2 = Aᵀ: both nilpotent (radius 0), but A1·A2 has radius a², so
    no P gives AᵢᵀPAᵢ ⪯ ρ²P with ρ < a (here a = 1.5 > 1: not certified)."""
    a = 1.5
    a1 = np.array([[0.0, a], [0.0, 0.0]])
    mats = [a1, a1.T]
    assert spectral_radius(a1) == 0.0 and spectral_radius(a1 @ a1.T) == pytest.approx(a * a)
    rho, status, _, _ = solve_common_lyapunov(mats, 0.0, 0.99)
    assert rho is None or rho >= 1.0, status
    best, _, _, _ = solve_common_lyapunov(mats, 0.0, None, max_solves=6)
    assert best is None  # the bisection never finds a verified ρ < 1


def test_balance_is_a_diagonal_similarity():
    rng = np.random.default_rng(0)
    d = np.diag([1e-3, 1.0, 1e4])
    mats = [d @ rng.normal(size=(3, 3)) @ np.linalg.inv(d) for _ in range(2)]
    out = balance(mats)
    for a, b in zip(mats, out):
        assert np.allclose(np.sort_complex(np.linalg.eigvals(a)), np.sort_complex(np.linalg.eigvals(b)))
        ratio = b / a  # D A D⁻¹: entry (i, j) scaled by s_j / s_i, the same for every matrix
        assert np.allclose(ratio, out[0] / mats[0])
    spread = lambda ms: np.ptp(np.log10(sum(np.abs(m) for m in ms)))  # noqa: E731
    assert spread(out) < spread(mats) - 3  # the 1e7 scale spread is balanced away


def test_verified_rate_bounds_every_switched_product():
    """Non-normal matrices near one stable A: V = ξᵀPξ contracting at ρ under every switching
    sequence means ρᵏ ≥ ρ(Aᵢ₁···Aᵢₖ) for every product — checked in numpy for k ≤ 4, so the
    verified ρ is never more optimistic than the switched system allows."""
    import itertools

    rng = np.random.default_rng(4)
    base = np.array([[0.5, 1.0, 0.0], [0.0, 0.6, 0.75], [0.0, 0.0, 0.4]])  # far from normal
    mats = [base + 0.05 * rng.normal(size=(3, 3)) for _ in range(3)]
    lo = max(spectral_radius(a) for a in mats)
    rho, status, _, _ = solve_common_lyapunov(balance(mats), lo, None)
    assert status == "optimal" and rho is not None and rho < 1.0
    for k in (1, 2, 3, 4):
        for seq in itertools.product(mats, repeat=k):
            prod = np.linalg.multi_dot(seq) if k > 1 else seq[0]
            assert spectral_radius(prod) ** (1.0 / k) <= rho + 1e-6
    assert rho < 1.01 * lo  # and close to the bound: a common P exists near the lower limit
