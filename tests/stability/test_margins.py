"""The loop with computation delay and its stability margins (issue 20 items 1–2), each
against an independent method: finite differences of the nonlinear delayed loop built from
the engine's compiled sample functions, the per-gain CasADi path, the closed-loop eigenvalue
crossing, and the simulated nonlinear loop made unstable by the extra gain / delay."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from conftest import ACTIVE_GAINS, STABLE_GAINS

from ehfls_tune.control import get_controller
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.sim.sample import plant_substeps
from ehfls_tune.stability.batch_certificate import (
    certificate_constraint,
    certificate_points,
    sampled_data_certificates,
)
from ehfls_tune.stability.certificate import sampled_data_certificate
from ehfls_tune.stability.delay import closed_loop, reduce_memory, scaled_open_loop
from ehfls_tune.stability.linearise import linearisation_gains, linearise
from ehfls_tune.stability.margins import loop_margins, margins_of
from ehfls_tune.stability.minimal import minimal_part
from ehfls_tune.stability.sample_map import one_sample_map, split_fn

CORNER = PAPER_PARAMETERS.scaled(
    viscous_damping_Ns_per_m=2.0, leakage_m3_per_s_Pa=5.0, bulk_modulus_Pa=0.7, moving_mass_kg=1.1
)
ABC_SLOW = dict(k1=100.0, k2=100.0, k3=100.0, gamma2=0.0, gamma4=0.0, gamma5=0.0, F1=0.0, F2=0.0, F3=0.0)
RASMC_SLOW = dict(
    h=10.0, beta=1.0, c1=150.0, c2=150.0, k1_bar=22500.0, k2_bar=150.0, eps1=0.0, eps2=0.0, eps3=0.0
)
NOMINAL_ONLY = dict(plants=[("nominal", PAPER_PARAMETERS)], operating_forces=[5e3])


class DelayedLoop:
    """The nonlinear loop with k samples of computation delay and an extra gain g on the
    valve command around the equilibrium (u = u* + g·(u_cmd − u*)), from the engine's
    compiled functions: the law and memory update of :class:`OneSampleMap.step`, the plant
    by ``plant_substeps`` with the pending command held."""

    def __init__(self, controller, gains, plant, f0, delay, gain=1.0):
        spec = get_controller(controller)
        self.m = one_sample_map(spec, linearisation_gains(spec, gains), None, plant, PAPER_PARAMETERS)
        self.lin = linearise(self.m, f0)
        self.f0, self.k, self.g = f0, int(delay), float(gain)
        self.umax = PAPER_PARAMETERS.valve_max_input_V
        self.u_star = float(np.clip(self.m.command(self.lin.state, f0), -self.umax, self.umax))
        self.true = np.asarray(self.m.true)

    def step(self, z: np.ndarray) -> np.ndarray:
        """z = (ξ, pending commands oldest first) ↦ z⁺."""
        n = self.m.n_states
        xi, q = z[:n], list(z[n:])
        nxt, ucmd = self.m.step(xi, self.f0)
        u = self.u_star + self.g * (float(np.clip(ucmd, -self.umax, self.umax)) - self.u_star)
        applied = q.pop(0) if self.k else u
        if self.k:
            q.append(u)
        ts = PAPER_PARAMETERS.sample_period_s
        x1, x2, x3, _, _ = plant_substeps(xi[0], xi[1], xi[2], 0.0, 0.0, applied, 0.0, 10, ts / 10, self.true)
        return np.concatenate([[x1, x2, x3], nxt[3:], q])

    def rest(self) -> np.ndarray:
        return np.concatenate([self.lin.state, [self.u_star] * self.k])

    def scale(self) -> np.ndarray:
        return np.concatenate([self.lin.scale, [self.umax] * self.k])

    def growth(self, n_steps: int = 3000, size: float = 1e-5) -> float:
        """max scaled deviation over the last 300 samples / the initial one; the plant states
        are perturbed (a memory the loop does not drive would keep its perturbation)."""
        z0, s = self.rest(), self.scale()
        z = z0.copy()
        z[:3] += size * s[:3] * np.array([1.0, -0.5, 0.7])
        late = 0.0
        for i in range(n_steps):
            z = self.step(z)
            d = float(np.max(np.abs((z - z0) / s)))
            if not math.isfinite(d) or d > 1e3 * size:
                return math.inf
            if i >= n_steps - 300:
                late = max(late, d)
        return late / size


def _linear_loop(loop: DelayedLoop, gain: float = 1.0) -> np.ndarray:
    """The delayed closed loop in SI units from the per-gain path (CasADi A, B_u, K)."""
    bu, kk = split_fn(loop.m)(loop.lin.state, loop.f0)
    n = loop.m.n_states
    a, b, c = scaled_open_loop(loop.lin.A, bu, kk, np.ones(n), 1.0)
    return closed_loop(a, b, c, loop.k, gain)


@pytest.mark.parametrize("delay", [1, 2])
@pytest.mark.parametrize("controller", ["pi", "abc", "rasmc"])
def test_delayed_jacobian_is_the_derivative_of_the_nonlinear_delayed_loop(controller, delay):
    loop = DelayedLoop(controller, ACTIVE_GAINS[controller], CORNER, 5e3, delay)
    z0, s = loop.rest(), loop.scale()
    assert np.allclose(loop.step(z0), z0, rtol=0, atol=1e-7 * np.max(s))  # pending = u*: a fixed point
    fd = np.empty((z0.size, z0.size))
    for j in range(z0.size):
        h = np.zeros(z0.size)
        h[j] = 1e-6 * s[j]
        fd[:, j] = (loop.step(z0 + h) - loop.step(z0 - h)) / (2 * h[j])
    A = _linear_loop(loop)
    scaled = lambda m: m / s[:, None] * s[None, :]  # noqa: E731
    err = np.abs(scaled(A) - scaled(fd)).max() / np.abs(scaled(fd)).max()
    assert err < 1e-5, err
    assert A.shape == (loop.m.n_states + delay,) * 2


@pytest.mark.parametrize("delay", [1, 2])
@pytest.mark.parametrize("controller", ["pi", "abc", "rasmc"])
def test_batched_delayed_radii_agree_with_the_per_gain_path(controller, delay):
    sets = [STABLE_GAINS[controller], ACTIVE_GAINS[controller]]
    pts = certificate_points(controller, sets, full_radius=True, delay_samples=delay)
    for i, g in enumerate(sets):
        ref = sampled_data_certificate(controller, g, lmi=False, delay_samples=delay)
        rr = np.array([p.spectral_radius for p in ref.points])
        rf = np.array([p.spectral_radius_full for p in ref.points])
        np.testing.assert_allclose(pts["rho"][i].ravel(), rr, rtol=1e-6)
        np.testing.assert_allclose(pts["rho_full"][i].ravel(), rf, rtol=1e-6)
        assert ref.delay_samples == delay
    objs = sampled_data_certificates(controller, sets, lmi=False, delay_samples=delay)
    assert [o.certified for o in objs] == [bool(np.max(pts["rho"][i]) < 1 - 1e-9) for i in range(2)]


def test_delay_zero_is_the_certificate_of_before():
    """k = 0 goes through the old code: identical radii and constraint values."""
    sets = [STABLE_GAINS["rasmc"], ACTIVE_GAINS["rasmc"]]
    a = certificate_points("rasmc", sets)
    b = certificate_points("rasmc", sets, delay_samples=0, split=True)
    np.testing.assert_array_equal(a["rho"], b["rho"])
    np.testing.assert_array_equal(a["A"], b["A"])
    np.testing.assert_array_equal(
        certificate_constraint("rasmc", sets), certificate_constraint("rasmc", sets, delay_samples=0)
    )
    with pytest.raises(ValueError, match=r"delay_samples=5; allowed: integers 0\.\.4"):
        certificate_points("rasmc", sets, delay_samples=5)


def test_more_delay_never_helps_these_loops():
    rho = [certificate_constraint("abc", [ABC_SLOW], delay_samples=k)[0] for k in range(4)]
    assert rho == sorted(rho) and rho[0] < 0 < rho[3]


@pytest.mark.parametrize(("controller", "gains", "delay"), [("abc", ABC_SLOW, 1), ("rasmc", RASMC_SLOW, 1)])
def test_gain_margin_is_where_a_closed_loop_eigenvalue_leaves_the_unit_circle(controller, gains, delay):
    r = loop_margins(controller, [gains], delay_samples=delay, **NOMINAL_ONLY)
    assert r["valid"][0]
    gm = 10 ** (r["gain_margin_dB"][0] / 20)
    loop = DelayedLoop(controller, gains, PAPER_PARAMETERS, 5e3, delay)
    bu, kk = split_fn(loop.m)(loop.lin.state, loop.f0)
    mp = minimal_part(loop.lin.scaled_A)
    red = reduce_memory(*scaled_open_loop(loop.lin.A, bu, kk, loop.lin.scale, loop.umax), mp.Q)
    rho = lambda g: np.max(np.abs(np.linalg.eigvals(closed_loop(*red, delay, g))))  # noqa: E731
    lo, hi = 1.0, 1.0
    while rho(hi) < 1.0:
        lo, hi = hi, hi * 1.05
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if rho(mid) < 1.0 else (lo, mid)
    assert abs(hi / gm - 1) < 1e-6, (hi, gm)
    assert rho(1.0) == pytest.approx(r["spectral_radius_max"][0], rel=1e-9)


@pytest.mark.parametrize(("controller", "gains", "delay"), [("abc", ABC_SLOW, 1), ("rasmc", RASMC_SLOW, 1)])
def test_simulated_loop_goes_unstable_at_the_gain_and_delay_margins(controller, gains, delay):
    """The nonlinear loop (small perturbation of the equilibrium) with the extra gain
    10^(GM/20)·(1 ± 10 %): decays below, grows above; with floor(DM) extra samples of delay
    it decays, with ceil(DM) it grows."""
    m = margins_of(controller, gains, delay_samples=delay, **NOMINAL_ONLY)
    assert m["valid"] and m["gain_margin_dB"] > 0.5
    g = 10 ** (m["gain_margin_dB"] / 20)
    assert DelayedLoop(controller, gains, PAPER_PARAMETERS, 5e3, delay, 0.9 * g).growth() < 1.0
    assert DelayedLoop(controller, gains, PAPER_PARAMETERS, 5e3, delay, 1.1 * g).growth() > 10.0
    dm = m["delay_margin_samples"]
    assert 0.1 < dm % 1 < 0.9  # not on an integer (the assertion below needs the distance)
    assert DelayedLoop(controller, gains, PAPER_PARAMETERS, 5e3, delay + math.floor(dm)).growth() < 1.0
    assert DelayedLoop(controller, gains, PAPER_PARAMETERS, 5e3, delay + math.ceil(dm)).growth() > 10.0


def test_margins_of_a_boundary_loop_and_of_unstable_or_saturated_sets():
    """The pre-issue-20 quickstart gains (tests/data/ideal_loop_quickstart.yaml) sit on the stability boundary (ρ ≈ 1 − 5e-8): margins ≈ 0;
    with one sample of delay it is unstable: no margins, never a crash."""
    from ehfls_tune.rig.gainfile import load_gain_file

    g = load_gain_file("tests/data/ideal_loop_quickstart.yaml")
    m0 = margins_of(g.controller, g.gains, g.options, g.nominal)
    assert m0["valid"] and m0["gain_margin_dB"] < 1e-3 and m0["phase_margin_deg"] < 0.1
    assert m0["crossover_Hz"] == pytest.approx(500.0, rel=1e-3)  # the pole at z = −1
    m1 = margins_of(g.controller, g.gains, g.options, g.nominal, delay_samples=1)
    assert not m1["valid"] and m1["gain_margin_dB"] is None and m1["spectral_radius_max"] > 1
    paper = get_controller("rasmc").resolve("paper")  # saturated at rest
    r = loop_margins("rasmc", [paper, STABLE_GAINS["rasmc"], {**STABLE_GAINS["rasmc"], "h": 1e300}])
    assert list(r["valid"]) == [False, True, False] and np.isnan(r["phase_margin_deg"][0])


# ----------------------------------------------------------------- study constraints

STUDY = {
    "name": "m",
    "controller": "abc",
    "tune": {"k1": {"low": 50, "high": 500}},
    "fixed": {k: v for k, v in ABC_SLOW.items() if k != "k1"},
    "scenarios": [{"disturbance": "step"}],
    "duration_s": 0.05,
    "objectives": [{"metric": "rmse"}],
}


def _spec(**kw):
    from ehfls_tune.tuning.spec.study_file import StudySpec

    return StudySpec.model_validate({**STUDY, **kw})


@pytest.mark.parametrize(
    ("constraint", "needle"),
    [
        ({"type": "gain_margin", "min_dB": -1}, "gain_margin: min_dB=-1.0; allowed: 0 <= min_dB <= 40"),
        ({"type": "phase_margin", "min_deg": 120}, "min_deg=120.0; allowed: 0 <= min_deg <= 90"),
        ({"type": "delay_margin", "min_samples": 1e9}, "allowed: 0 <= min_samples <= 20"),
        ({"type": "sampled_data", "max_radius": 0}, "max_radius=0.0; allowed: 0 < max_radius <= 1"),
        ({"type": "sampled_data", "max_radius": 1.5}, "allowed: 0 < max_radius <= 1"),
        ({"type": "phase_margin", "min_dB": 3}, "constraint phase_margin takes no 'min_dB'"),
        ({"type": "gain_margin", "min": 3}, "takes no 'min' or 'max' (its bound is 'min_dB')"),
        ({"type": "rmse", "max": 9, "max_radius": 0.9}, "constraint rmse takes no 'max_radius'"),
    ],
)
def test_margin_constraint_errors_name_the_key_and_range(constraint, needle):
    with pytest.raises(ValueError, match=re.escape(needle)):
        _spec(constraints=[constraint])


def test_default_margins_fill_in_and_margins_none_opts_out():
    from ehfls_tune.tuning.problem.constraints import (
        DEFAULT_MARGINS,
        Margin,
        SampledData,
        constraint_names,
        study_constraints,
    )

    assert constraint_names(_spec()) == [
        "diverged",
        "gain_margin",
        "phase_margin",
        "delay_margin",
        "sampled_data",
    ]
    assert constraint_names(_spec(margins="none")) == ["diverged"]
    cons = study_constraints(
        _spec(constraints=[{"type": "gain_margin", "min_dB": 10}, {"type": "sampled_data"}])
    )
    assert [c.name for c in cons] == [
        "diverged",
        "gain_margin",
        "sampled_data",
        "phase_margin",
        "delay_margin",
    ]
    assert cons[1].minimum == 10 and cons[2].max_radius is None  # named: today's meaning, ρ < 1
    assert cons[3].minimum == DEFAULT_MARGINS["phase_margin"] and isinstance(cons[4], Margin)
    assert (
        isinstance(study_constraints(_spec())[-1], SampledData)
        and study_constraints(_spec())[-1].max_radius == 0.999
    )
    rig = study_constraints(
        _spec(scenarios=[{"disturbance": "step"}, {"disturbance": "step", "sensors": "rig"}])
    )
    assert all(c.loop.delay_samples == 1 for c in rig[1:])  # the study's timing: its slowest loop
    assert _spec(margins="default").problem_hash() == _spec().problem_hash()
    assert _spec(margins="none").problem_hash() != _spec().problem_hash()
    with pytest.raises(ValueError, match="gain_margin given twice"):
        _spec(constraints=[{"type": "gain_margin"}, {"type": "gain_margin", "min_dB": 3}])


def test_margin_constraints_are_feasible_exactly_when_the_margins_meet_them():
    from ehfls_tune.tuning.problem.constraints import Batch, LoopCheck, Margin, SampledData

    sets = [ABC_SLOW, STABLE_GAINS["abc"], get_controller("abc").resolve(None, {**ABC_SLOW, "k1": 1e5})]
    batch = Batch(sets, np.zeros((3, 1), bool), {}, "abc", {}, PAPER_PARAMETERS)
    loop = LoopCheck(1)
    r = loop_margins("abc", sets, delay_samples=1)
    gm, dm = Margin("gain_margin", 2.0, loop), Margin("delay_margin", 1.0, loop)
    g_gm, g_dm = gm.evaluate(batch), dm.evaluate(batch)
    assert loop.margins(batch) is loop.margins(batch)  # computed once per batch
    assert r["valid"][0] and not r["valid"][2]
    assert g_gm[0] == pytest.approx(2.0 - r["gain_margin_dB"][0]) and g_dm[0] == pytest.approx(
        1.0 - r["delay_margin_samples"][0]
    )
    assert g_gm[2] == g_dm[2] == 100.0  # no margins: violated
    radius = SampledData(0.99, loop).evaluate(batch)
    assert radius[0] == pytest.approx(r["spectral_radius_max"][0] - 0.99, abs=1e-8)
    np.testing.assert_array_equal(
        SampledData(None, LoopCheck(1)).evaluate(batch),
        certificate_constraint("abc", sets, delay_samples=1),
    )


def test_batched_margins_agree_with_the_frequency_response_and_the_delay_identity():
    """Two implementations — the batched complex-step margins (stability/margins.py) and the
    CasADi frequency response on a grid (stability/frequency.py) — give the same margins of the
    committed quickstart gains at the nominal plant; one more sample of delay costs exactly one
    sample of delay margin and leaves the gain crossover where it was."""
    from ehfls_tune.rig.gainfile import load_gain_file
    from ehfls_tune.stability.frequency import frequency_response

    g = load_gain_file("results/quickstart/best.yaml")
    got = {}
    for k in (0, 1):
        m = margins_of(
            g.controller, g.gains, g.options, g.nominal, delay_samples=k,
            plants=[("nominal", g.nominal)], operating_forces=[5000.0],
        )  # fmt: skip
        f = frequency_response(g.controller, g.gains, g.options, g.nominal, delay_samples=k, force_N=5000.0)
        fm = f.margins()
        for key in ("gain_margin_dB", "phase_margin_deg", "delay_margin_samples"):
            assert m[key] == pytest.approx(fm[key], rel=2e-3, abs=1e-3), (k, key)
        got[k] = m
    assert got[0]["delay_margin_samples"] == pytest.approx(got[1]["delay_margin_samples"] + 1, abs=1e-3)
    assert got[0]["crossover_Hz"] == pytest.approx(got[1]["crossover_Hz"], rel=1e-6)
