"""Batched work cut over threads gives the same values bit for bit as one call."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from ehfls_tune.sim import point_threads
from ehfls_tune.sim.point_threads import MIN_PER_PART, over_points, stacked


@pytest.fixture
def two_threads():
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has one thread here")
    before = numba.get_num_threads()
    numba.set_num_threads(2)
    yield
    numba.set_num_threads(before)


def test_stacked_lapack_in_parts_equals_one_call(two_threads):
    rng = np.random.default_rng(3)
    a = rng.standard_normal((3 * MIN_PER_PART + 5, 6, 6))
    b = rng.standard_normal((a.shape[0], 6))
    assert len(point_threads._parts(a.shape[0], MIN_PER_PART)) == 2
    assert np.array_equal(stacked(np.linalg.eigvals, a), np.linalg.eigvals(a))
    lam, vec = stacked(np.linalg.eig, a)
    ref_lam, ref_vec = np.linalg.eig(a)
    assert np.array_equal(lam, ref_lam) and np.array_equal(vec, ref_vec)
    assert np.array_equal(stacked(lambda m, v: m @ v[..., None], a, b), a @ b[..., None])
    with (
        np.errstate(divide="raise"),
        pytest.raises(FloatingPointError),
    ):  # the caller's error state holds in the parts
        stacked(lambda m: 1.0 / (m * 0.0), a)


def test_over_points_covers_every_point_once_and_reraises(two_threads):
    seen = np.zeros(101, dtype=int)

    def run(s):
        seen[s] += 1

    over_points(run, seen.size)
    assert np.all(seen == 1)
    assert len(point_threads._parts(seen.size, point_threads.MIN_CHUNK)) == 2

    def broken(s):
        if s.start > 0:
            raise ValueError("second part")

    with pytest.raises(ValueError, match="second part"):
        over_points(broken, seen.size)
