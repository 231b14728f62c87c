"""Shared fixtures: well-behaved gain sets per controller.

All three stay unsaturated and bounded on the canonical scenarios and their sampled 1 kHz
loops are certified (spectral radius < 1 over the uncertainty box, see
tests/test_sampled_data.py).  The RASMC set does not satisfy the paper's Q ≻ 0.
"""

import pytest

STABLE_GAINS = {
    "pi": dict(kp=1e-5, ki=1e-5),   # kp = 1e-4 is a bounded 50 Hz limit cycle
    "abc": dict(k1=300.0, k2=300.0, k3=300.0, gamma2=0.0, gamma4=0.0, gamma5=0.0, F1=0.0, F2=0.0, F3=0.0),
    "rasmc": dict(h=10.0, beta=1.0, c1=300.0, c2=300.0, k1_bar=9e4, k2_bar=300.0,
                  eps1=0.0, eps2=0.0, eps3=0.0),
}


@pytest.fixture
def stable_gains():
    return {k: dict(v) for k, v in STABLE_GAINS.items()}
