"""Batched minimal part against the reference's on the same Jacobians, where A_MP is huge.

Regression: at gains far beyond their bounds a memory row of the scaled A reaches ~1e26;
the batched path used to take ρ from a Π-compressed n × n matrix, whose round-off in the
removed directions times that row moved ρ by up to 49 % (659 790 instead of 448 155).
"""

from __future__ import annotations

import numpy as np

from ehfls_tune.stability.batch_certificate import certificate_points
from ehfls_tune.stability.minimal import minimal_part

#: a 'wide' gain set of benchmarks/certificate.py (seed 0): scaled A[Υ̂3, ·] ≈ 8e26, ρ ≈ 4.5e5
HUGE_A_MP = {
    "h": 15.762559421491869,
    "beta": 0.0015855848453639218,
    "c1": 1392.897194375797,
    "c2": 0.05922643735088393,
    "k1_bar": 901966.8556723291,
    "k2_bar": 546966119.1443257,
    "eps1": 4.912942666682084e-18,
    "eps2": 4.507127124552972e-31,
    "eps3": 68566480.78460994,
    "phi": 0.0,
}


def test_batched_radius_matches_reference_minimal_part_on_same_jacobians():
    pts = certificate_points("rasmc", [HUGE_A_MP], full_radius=True)
    n = pts["A"].shape[-1]
    A = pts["A"].reshape(-1, n, n)
    scale = pts["scale"].reshape(-1, n)
    ok = pts["in_range"].ravel()
    assert ok.all()
    rho_b = pts["rho"].ravel()
    neutral = pts["neutral"].ravel()
    big = 0
    for i in range(A.shape[0]):
        at = A[i] / scale[i][:, None] * scale[i][None, :]
        big += np.abs(at).max() > 1e20
        mp = minimal_part(at)
        rho_r = np.max(np.abs(np.linalg.eigvals(mp.A_min)))
        assert abs(rho_b[i] - rho_r) <= 1e-9 * rho_r, (i, rho_b[i], rho_r)
        assert neutral[i] == mp.neutral.size
        # the minimal part keeps every mode but the removed neutral ones (eig(A) ⊇ eig(A_min))
        assert abs(np.max(np.abs(np.linalg.eigvals(at))) - max(rho_r, 1.0)) <= 1e-9 * rho_r
    assert big > 0  # the regime the regression is about
