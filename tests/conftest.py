"""Shared fixtures (well-behaved gain sets per controller) and the `postgres` marker's rule.

All three gain sets stay unsaturated and bounded on the canonical scenarios and their
sampled 1 kHz loops are certified (spectral radius < 1 over the uncertainty box, see
tests/stability/test_sampled_data.py).  The RASMC set does not satisfy the paper's Q ≻ 0.

A `postgres` test skips with a reason when no server answers at EHFLS_TEST_PG, and fails
instead under CI (CI=true or EHFLS_REQUIRE_POSTGRES=1).
"""

import functools
import os
import socket
from urllib.parse import urlsplit

import pytest

#: the PostgreSQL server the ``postgres`` tests use (the tests read the same variable)
PG_URL = os.environ.get("EHFLS_TEST_PG", "postgresql://postgres@127.0.0.1:5432/test")

STABLE_GAINS = {
    "pi": dict(kp=1e-5, ki=1e-5),  # kp = 1e-4 is a bounded 50 Hz limit cycle
    "abc": dict(k1=300.0, k2=300.0, k3=300.0, gamma2=0.0, gamma4=0.0, gamma5=0.0, F1=0.0, F2=0.0, F3=0.0),
    "rasmc": dict(
        h=10.0, beta=1.0, c1=300.0, c2=300.0, k1_bar=9e4, k2_bar=300.0, eps1=0.0, eps2=0.0, eps3=0.0
    ),
}


#: gain sets with every memory coupling active (adaptation on, boundary layer, F1/F2):
#: the certificate tests' linearisation cases
ACTIVE_GAINS = {
    "pi": dict(kp=1e-5, ki=1e-5),
    "abc": dict(
        k1=300.0, k2=300.0, k3=300.0, gamma2=1e-12, gamma4=1e-2, gamma5=1e-18, F1=10.0, F2=10.0, F3=0.0
    ),
    "rasmc": dict(
        h=10.0,
        beta=1e3,
        phi=1e5,
        c1=300.0,
        c2=300.0,
        k1_bar=9e4,
        k2_bar=300.0,
        eps1=1e-12,
        eps2=1e-19,
        eps3=1e-3,
    ),
}


@pytest.fixture
def stable_gains():
    return {k: dict(v) for k, v in STABLE_GAINS.items()}


def postgres_required() -> bool:
    """CI (``CI=true``) or ``EHFLS_REQUIRE_POSTGRES=1``: a missing server fails the
    ``postgres`` tests instead of skipping them."""
    return os.environ.get("CI", "").lower() == "true" or os.environ.get("EHFLS_REQUIRE_POSTGRES") == "1"


@functools.cache
def postgres_unreachable() -> str | None:
    """Why no server answers at :data:`PG_URL` (a TCP connect, 1 s at most), or None."""
    url = urlsplit(PG_URL)
    host, port = url.hostname or "127.0.0.1", url.port or 5432
    try:
        socket.create_connection((host, port), timeout=1.0).close()
    except OSError as exc:
        return (
            f"no PostgreSQL server answers on {host}:{port} ({exc.strerror or exc}); "
            "start one or point EHFLS_TEST_PG=postgresql://… at one"
        )
    return None


def pytest_runtest_setup(item):
    if item.get_closest_marker("postgres") is None or (reason := postgres_unreachable()) is None:
        return
    if postgres_required():
        pytest.fail(f"{reason} — required here (CI=true or EHFLS_REQUIRE_POSTGRES=1)", pytrace=False)
    pytest.skip(reason)
