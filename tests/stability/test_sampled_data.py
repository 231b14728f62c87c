"""Sampled-data certificate (issue 3): one-sample map, linearisation, neutral modes,
certificate vs simulation, constraint and the JSON check report."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import ACTIVE_GAINS as ACTIVE
from conftest import STABLE_GAINS as CERTIFIED

from ehfls_tune.control import get_controller, laws
from ehfls_tune.model import plant as plant_eqs
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.model.scenarios import Scenario, Uncertainty, build_instances
from ehfls_tune.model.symbolic import symbolic
from ehfls_tune.sim.simulate import memory_columns, simulate
from ehfls_tune.stability.batch_certificate import certificate_constraint
from ehfls_tune.stability.certificate import sampled_data_certificate
from ehfls_tune.stability.check import check_gains
from ehfls_tune.stability.linearise import linearisation_gains, linearise, state_scales
from ehfls_tune.stability.minimal import minimal_part
from ehfls_tune.stability.q_matrix import positive_definite_sylvester, q_margin
from ehfls_tune.stability.sample_map import OneSampleMap, one_sample_map

CORNER = PAPER_PARAMETERS.scaled(
    viscous_damping_Ns_per_m=2.0, leakage_m3_per_s_Pa=5.0, bulk_modulus_Pa=0.7, moving_mass_kg=1.1
)
SCENARIOS = [Scenario(disturbance=d) for d in ("none", "step", "random")] + [
    Scenario(disturbance="random", uncertainty=Uncertainty(n_plants=4, seed=3))
]


def _central_differences(
    m: OneSampleMap, x0: np.ndarray, f0: float, scale: np.ndarray, rel_step: float = 1e-5
) -> np.ndarray:
    n = x0.size
    out = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = rel_step * scale[j]
        out[:, j] = (m(x0 + e, f0) - m(x0 - e, f0)) / (2 * e[j])
    return out


# ------------------------------------------------------------------ the map


def test_one_sample_map_reproduces_engine_trace():
    """Iterating the map from the engine's own states gives the engine's next states."""
    for controller in ("pi", "abc", "rasmc"):
        sc = Scenario(disturbance="random", duration_s=0.05)
        res = simulate(controller, ACTIVE[controller], sc, traces=True)
        inst = build_instances([sc], PAPER_PARAMETERS)
        tr = res.trace_frame()
        xi = np.column_stack(
            [tr.force_N, tr.velocity_m_s, tr.pressure_Pa] + [tr[c] for c in memory_columns(controller)]
        )
        m = one_sample_map(controller, ACTIVE[controller])
        ref, xc = inst.reference[0], inst.disturbance[0]
        scale = state_scales(controller, ACTIVE[controller])
        for k in range(len(tr) - 1):
            nxt = m(xi[k], *ref[:, k], xd=tr.xd_m[k], vd=tr.vd_m_s[k], xc=xc[k])
            np.testing.assert_allclose(
                nxt / scale, xi[k + 1] / scale, rtol=0, atol=1e-12, err_msg=f"{controller} sample {k}"
            )


def test_symbolic_functions_evaluate_like_numba():
    p = PAPER_PARAMETERS.vector()
    args = (5000.0, 1e-3, 2.6e6, 1e-4, 2e-3, 1.5, 2e-4, 1e-4) + tuple(p[:12])
    np.testing.assert_allclose(
        symbolic(plant_eqs.rk4_substep)(*args), plant_eqs.rk4_substep(*args), rtol=1e-15
    )
    g = ACTIVE["rasmc"]
    largs = (
        5010.0,
        1e-4,
        2.66e6,
        1e-3,
        0.1,
        5000.0,
        100.0,
        10.0,
        1.0,
        1.0,
        2.0,
        3.0,
        g["h"],
        g["beta"],
        g["c1"],
        g["c2"],
        g["k1_bar"],
        g["k2_bar"],
        g["eps1"],
        g["eps2"],
        g["eps3"],
        0.0,
        p[0],
        *p[1:7],
        1e-3,
    )
    np.testing.assert_allclose(symbolic(laws.rasmc_law)(*largs), laws.rasmc_law(*largs), rtol=1e-13)
    # smoothed sgn (per calling function): switch(σ, 0) → tanh(σ/w) inside rasmc_law only
    smooth = symbolic(laws.rasmc_law, {"rasmc_law": 1e300})  # w → ∞: relay vanishes
    no_relay = largs[:13] + (0.0,) + largs[14:]
    np.testing.assert_allclose(smooth(*largs)[0], laws.rasmc_law(*no_relay)[0], rtol=1e-12)
    assert symbolic(laws.rasmc_law, {"rasmc_law": 1e300}) is smooth  # memoised


@pytest.mark.parametrize("controller", ["pi", "abc", "rasmc"])
def test_linearisation_matches_finite_differences(controller):
    """CasADi Jacobian of the re-bound equations ≡ central differences of the numba map."""
    gains = ACTIVE[controller]
    m = one_sample_map(controller, linearisation_gains(controller, gains), None, CORNER, PAPER_PARAMETERS)
    for f0, tol in ((5e3, 1e-6), (1e4, 1e-6), (0.0, 1e-4)):  # F0 = 0: sgn kinks at zero flow
        lin = linearise(m, f0)
        assert lin.converged and not lin.saturated
        fd = _central_differences(m, lin.state, f0, lin.scale)
        fd_scaled = fd / lin.scale[:, None] * lin.scale[None, :]
        err = np.abs(lin.scaled_A - fd_scaled).max() / max(1.0, np.abs(fd_scaled).max())
        assert err < tol, f"{controller} F0={f0}: max scaled error {err:.3g}"
        # the operating point is a fixed point of the real map
        np.testing.assert_allclose(m(lin.state, f0) / lin.scale, lin.state / lin.scale, rtol=0, atol=1e-10)


def test_operating_point_keeps_uncontrollable_memory():
    """RASMC with ε = 0 cannot cancel a 5× leakage: the equilibrium keeps Υ̂ = 0 and has a
    steady-state force error instead (what the engine reaches from Υ̂(0) = 0)."""
    true = PAPER_PARAMETERS.scaled(leakage_m3_per_s_Pa=5.0)
    g = CERTIFIED["rasmc"]
    m = one_sample_map("rasmc", linearisation_gains("rasmc", g), None, true, PAPER_PARAMETERS)
    lin = linearise(m, 1e4)
    assert lin.converged
    assert np.all(lin.state[3:] == 0.0)
    assert 1e3 < 1e4 - lin.state[0] < 5e3
    x = lin.state
    for _ in range(2000):
        x = m(x, 1e4)
    np.testing.assert_allclose(x / lin.scale, lin.state / lin.scale, atol=1e-9)


# ------------------------------------------------------------ neutral modes


@pytest.mark.parametrize(
    "eps, expected", [((1e-12, 1e-19, 1e-3), 2), ((0.0, 0.0, 1e-3), 2), ((0.0, 0.0, 0.0), 3)]
)
def test_rasmc_neutral_modes(eps, expected):
    g = dict(CERTIFIED["rasmc"], eps1=eps[0], eps2=eps[1], eps3=eps[2])
    m = one_sample_map("rasmc", linearisation_gains("rasmc", g), None, CORNER, PAPER_PARAMETERS)
    for f0 in (0.0, 5e3):
        at = linearise(m, f0).scaled_A
        mp = minimal_part(at)
        assert len(mp.neutral) == expected
        np.testing.assert_allclose(mp.neutral, 1.0, atol=1e-12)
        assert mp.A_min.shape == (6 - expected,) * 2
        # exact decomposition: eig(A) = eig(A_min) ∪ neutral
        full = np.sort_complex(np.linalg.eigvals(at))
        parts = np.sort_complex(np.concatenate([np.linalg.eigvals(mp.A_min), mp.neutral]))
        np.testing.assert_allclose(parts, full, atol=1e-9)


def test_pi_integrator_is_in_the_loop():
    m = one_sample_map("pi", CERTIFIED["pi"])
    mp = minimal_part(linearise(m, 5e3).scaled_A)
    assert mp.neutral.size == 0 and mp.A_min.shape == (4, 4)
    m0 = one_sample_map("pi", dict(kp=1e-5, ki=0.0))  # K_I = 0: Σe never acts
    mp0 = minimal_part(linearise(m0, 5e3).scaled_A)
    assert mp0.neutral.size == 1 and mp0.A_min.shape == (3, 3)


# ------------------------------------------------------- certificate vs simulation


@pytest.mark.parametrize("controller", ["pi", "abc", "rasmc"])
def test_certified_examples_stay_bounded(controller):
    cert = sampled_data_certificate(controller, CERTIFIED[controller], lmi=controller != "pi")
    assert cert.certified, cert.notes
    assert cert.spectral_radius_max < 1.0
    assert len(cert.spectral_radii) == 17 * 3
    assert {f for _, f, _ in cert.spectral_radii} == {0.0, 5000.0, 10000.0}
    if controller != "pi":
        assert cert.lmi_certified and cert.lmi_status == "optimal"
        assert cert.spectral_radius_max <= cert.rho_lmi < 1.0
    res = simulate(controller, CERTIFIED[controller], SCENARIOS)
    assert not res.diverged.any()
    assert res.saturation_fraction.max() <= 0.01


@pytest.mark.parametrize("controller", ["pi", "rasmc"])
def test_paper_gains_rejected_and_saturate(controller):
    spec = get_controller(controller)
    gains, opts = spec.resolve("paper"), spec.resolve_options("paper")
    cert = sampled_data_certificate(controller, gains, opts, lmi=False)
    assert not cert.certified
    assert cert.spectral_radius_max > 1.5
    assert "spectral radius" in cert.notes and cert.worst[0] in cert.notes
    res = simulate(controller, gains, SCENARIOS, options=opts)
    assert np.all(res.diverged | (res.saturation_fraction > 0.5))


def test_issue_pi_example_is_a_50hz_limit_cycle():
    """kp=1e-4, ki=1e-5 destabilises the hydraulic–mechanical resonance (≈ 50 Hz): the
    certificate rejects it; in simulation the instability saturates into a 50 Hz limit
    cycle (bounded, unsaturated valve — so the simulator alone does not flag it)."""
    g = dict(kp=1e-4, ki=1e-5)
    cert = sampled_data_certificate("pi", g, lmi=False)
    assert not cert.certified and cert.spectral_radius_max > 1.01
    lin = linearise(one_sample_map("pi", g), 5e3)
    ev = np.linalg.eigvals(lin.A)
    unstable = ev[np.abs(ev) > 1]
    freq = np.abs(np.angle(unstable)) / (2 * math.pi * PAPER_PARAMETERS.sample_period_s)
    assert np.all((45 < freq) & (freq < 56))
    res = simulate("pi", [g, CERTIFIED["pi"]], Scenario(), traces=True)
    err = res.trace_frame(0).error_N.to_numpy()[1000:]
    spectrum = np.abs(np.fft.rfft(err - err.mean()))
    f = np.fft.rfftfreq(err.size, PAPER_PARAMETERS.sample_period_s)
    assert 45 < f[np.argmax(spectrum)] < 56
    assert res.chattering_energy_V2[0, 0] > 100 * res.chattering_energy_V2[1, 0]


# ------------------------------------------------------------ constraint, check


def test_certificate_constraint_signs():
    gains = [CERTIFIED["pi"], get_controller("pi").resolve("paper")]
    g = certificate_constraint("pi", gains, None, PAPER_PARAMETERS)
    assert g.shape == (2,)
    assert g[0] < 0 < g[1]
    np.testing.assert_allclose(
        g[1], sampled_data_certificate("pi", gains[1], lmi=False).spectral_radius_max - 1 + 1e-9
    )
    # the PI leaves the resonance to the plant's own damping: stable at every vertex but
    # no common quadratic Lyapunov function over the box → infeasible with lmi=True
    assert certificate_constraint("pi", gains[:1], lmi=True)[0] == 1.0


def test_check_gains_report():
    rep = check_gains("rasmc", CERTIFIED["rasmc"], {})
    text = json.dumps(rep, allow_nan=False)
    assert json.loads(text)["sampled_data_certified"] is True
    for key in (
        "q_margin",
        "q_margin_lmi",
        "q_positive_definite",
        "sampled_data_certified",
        "spectral_radius_max",
        "spectral_radii",
        "worst_vertex",
        "neutral_modes",
        "lmi_status",
        "notes",
    ):
        assert key in rep
    # this example violates the paper's (continuous-time, sufficient) Q ≻ 0 condition
    # (c1 (c2 + k̄2) < (k̄1 − 1)²/4) although its sampled loop is certified
    g = CERTIFIED["rasmc"]
    q_args = (g["h"], g["c1"], g["c2"], g["k1_bar"], g["k2_bar"])
    assert rep["q_positive_definite"] is bool(positive_definite_sylvester(*q_args)) is False
    assert rep["q_margin"] == pytest.approx(float(q_margin(*q_args))) and rep["q_margin"] < 0
    assert rep["neutral_modes"] == 3 and rep["lmi_certified"] is True
    assert {"vertex", "force_N", "rho"} <= set(rep["spectral_radii"][0])
    pi = check_gains("pi", get_controller("pi").resolve("paper"), None, lmi=False)
    json.dumps(pi, allow_nan=False)
    assert pi["q_margin"] is None and pi["q_positive_definite"] is None
    assert pi["sampled_data_certified"] is False and pi["spectral_radius_max"] > 1
    assert "F0=" in pi["worst_vertex"]
