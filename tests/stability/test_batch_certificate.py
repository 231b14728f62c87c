"""Batched sampled-data certificate (issue 13 item 1) against the per-gain reference, and a
verdict in bounded time for any finite gains (issue 11 item 7)."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ACTIVE_GAINS as ACTIVE
from conftest import STABLE_GAINS as CERTIFIED

from ehfls_tune.control import get_controller
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.stability import batch
from ehfls_tune.stability.batch_certificate import (
    certificate_constraint,
    certificate_points,
    sampled_data_certificates,
)
from ehfls_tune.stability.certificate import sampled_data_certificate
from ehfls_tune.stability.linearise import linearisation_gains, linearise
from ehfls_tune.stability.sample_map import jacobian_fn, one_sample_map

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("bench_certificate", ROOT / "benchmarks" / "certificate.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)

CORNER = PAPER_PARAMETERS.scaled(
    viscous_damping_Ns_per_m=2.0, leakage_m3_per_s_Pa=5.0, bulk_modulus_Pa=0.7, moving_mass_kg=1.1
)


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["pi", "abc", "rasmc"])
def test_compiled_map_is_the_real_map_and_jacobian_matches_casadi(controller):
    """Φ(ξ) of the kernel is bit-identical to the per-gain (engine) map; the complex-step
    Jacobian agrees with CasADi's AD of the same equations to round-off."""
    spec = get_controller(controller)
    g = linearisation_gains(controller, ACTIVE[controller])
    m = one_sample_map(controller, g, None, CORNER, PAPER_PARAMETERS)
    for f0 in (0.0, 5e3, 1e4):
        lin = linearise(m, f0)
        xi = lin.state + 1e-3 * lin.scale * np.linspace(-1, 1, lin.state.size)  # off-equilibrium
        nxt, A, ucmd = batch.map_and_jacobian(
            spec,
            xi[None],
            np.array([f0]),
            spec.vector(g)[None],
            PAPER_PARAMETERS.vector(),
            CORNER.vector()[None],
            10,
            lin.scale[None],
        )
        ref_next, ref_u = m.step(xi, f0)
        np.testing.assert_array_equal(nxt[0], ref_next)
        assert ucmd[0] == ref_u
        _, ref_A = jacobian_fn(m)(xi, f0)
        scaled = lambda a: a / lin.scale[:, None] * lin.scale[None, :]  # noqa: E731
        err = np.abs(scaled(A[0]) - scaled(ref_A)).max() / np.abs(scaled(ref_A)).max()
        assert err < 1e-12, f"{controller} F0={f0}: {err:.3g}"


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["pi", "abc", "rasmc"])
def test_batched_verdicts_and_radii_agree_with_reference(controller):
    """~30 random sets (in bounds, far beyond, memories switched off, one gain 1e30…1e300)
    plus the certified and the paper examples: equal verdicts, radii within 1e-6."""
    spec = get_controller(controller)
    sets = bench.mixed_gain_sets(controller, 28, seed=11) + [CERTIFIED[controller], ACTIVE[controller]]
    if controller != "abc":  # ABC's paper gains need the paper scaling option
        sets.append(spec.resolve("paper"))
    else:  # round-off once grew the controllable projector beyond rank m (radius 3.4 vs 9)
        sets.append(bench.mixed_gain_sets("abc", 1000, 0)[607])
    r = bench.compare(controller, sets)
    assert r["verdicts_equal"], r["verdict_mismatches"]
    assert r["max_rel_radius_diff"] <= 1e-6
    assert r["convergence_mismatches"] == 0
    assert r["certified"] >= 1 and r["certified"] < len(sets)
    pts = certificate_points(controller, sets, full_radius=False)
    assert (~pts["in_range"]).any() and pts["in_range"].any()  # extreme sets are in there
    assert r["points_compared"] > 0.5 * len(sets) * 51


def test_batched_certificate_objects_match_reference():
    for controller, gains, lmi in (
        ("rasmc", ACTIVE["rasmc"], True),
        ("abc", ACTIVE["abc"], False),
        ("pi", get_controller("pi").resolve("paper"), False),
    ):
        ref = sampled_data_certificate(controller, gains, lmi=lmi)
        (got,) = sampled_data_certificates(controller, [gains], lmi=lmi)
        assert got.certified == ref.certified and got.lmi_certified == ref.lmi_certified
        assert got.neutral_modes == ref.neutral_modes and got.worst == ref.worst
        np.testing.assert_allclose(
            [r for _, _, r in got.spectral_radii], [r for _, _, r in ref.spectral_radii], rtol=1e-9
        )
        assert got.reason == ref.reason


def test_newton_iterates_when_the_adaptation_cannot_cancel_a_mismatch():
    """ε = 0 with a leakage mismatch: the batched Newton finds the reference's equilibrium
    with a steady-state force error (several iterations), not F = F0."""
    plants = [("leaky", PAPER_PARAMETERS.scaled(leakage_m3_per_s_Pa=5.0))]
    pts = certificate_points("rasmc", [CERTIFIED["rasmc"]], plants=plants, operating_forces=[1e4])
    ref = linearise(
        one_sample_map("rasmc", linearisation_gains("rasmc", CERTIFIED["rasmc"]), None, plants[0][1]),
        1e4,
        pts["scale"][0, 0, 0],
    )
    assert pts["converged"][0, 0, 0] and pts["iterations"][0, 0, 0] > 1
    np.testing.assert_allclose(pts["state"][0, 0, 0] / ref.scale, ref.state / ref.scale, atol=1e-9)
    assert 1e3 < 1e4 - pts["state"][0, 0, 0, 0] < 5e3


@pytest.mark.parametrize(
    "args, kind",
    [
        (["--controller", "rasmc", "--preset", "paper", "--gain", "c1=1e150"], "rasmc"),
        (["--controller", "rasmc", "--preset", "paper", "--gain", "c1=1e100"], "rasmc"),
        (["--controller", "pi", "--gain", "kp=1e300", "--gain", "ki=1e300"], "pi"),
    ],
)
@pytest.mark.slow
def test_check_extreme_gains_gives_a_verdict(args, kind):
    """No LinAlgError, no endless SVD: not certified, with the reason, exit 1."""
    cmd = [sys.executable, "-m", "ehfls_tune.cli", "check", *args]
    r = subprocess.run(cmd + ["--json"], capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr and r.stderr.strip() == ""
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 1
    rep = json.loads(lines[0])
    assert rep["sampled_data_certified"] is False
    assert rep["reason"].startswith(("non-finite Jacobian", "gain "))
    text = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert text.returncode == 1 and "Traceback" not in text.stderr
    verdict = [ln for ln in text.stdout.splitlines() if "sampled-data" in ln]
    assert len(verdict) == 1 and "NOT certified (" + rep["reason"] in verdict[0]


def test_gains_beyond_the_numeric_range_are_not_certified():
    """ABC with γ4 = 1e75: γ4·ẋ_p·z3 turns the equilibrium's round-off into O(1) Jacobian
    entries (CasADi and the complex step then disagree); both paths say no, with the reason."""
    g = dict(
        k1=1.26e3, k2=8.15, k3=185.0, gamma2=5e-19, gamma4=1.65e75, gamma5=4.8e-17, F1=4.2e4, F2=1e7, F3=23.3
    )
    assert certificate_constraint("abc", [g])[0] == 1.0
    assert certificate_constraint("abc", [g], reference=True)[0] >= 1.0
    cert = sampled_data_certificate("abc", g, lmi=False)
    assert not cert.certified and cert.reason.startswith("gain gamma4=")


def test_constraint_of_extreme_and_empty_batches():
    g = certificate_constraint(
        "rasmc", [dict(get_controller("rasmc").resolve("paper"), c1=1e150), CERTIFIED["rasmc"]]
    )
    assert g[0] == 1.0 and g[1] < 0
    assert certificate_constraint("pi", []).shape == (0,)
