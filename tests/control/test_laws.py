"""The control laws, module by module, against hand computations and design identities.

The equation functions are called through ``.py_func`` (the plain Python the engine
compiles), so these tests need no numba compilation; the engine's runs of the same laws
are tested in tests/sim and tests/control/test_extra_controller.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ehfls_tune.control.abc import ABC, abc_initial_memory, abc_virtual_controls
from ehfls_tune.control.command import valve_command
from ehfls_tune.control.controller import N_MEMORY, Controller, MemoryState, Relay
from ehfls_tune.control.gains import GainError, GainSpec, check_gain_value
from ehfls_tune.control.jets import jet_lin, jet_mul, jet_shift
from ehfls_tune.control.pi import PI, pi_control, pi_law, pi_memory_scales
from ehfls_tune.control.rasmc import RASMC, rasmc_kappa_squared, rasmc_law, rasmc_surface
from ehfls_tune.model.parameters import PAPER_PARAMETERS
from ehfls_tune.model.plant import valve_flow
from ehfls_tune.model.symbolic import py_func

NOM = PAPER_PARAMETERS
KF = NOM.sensor_stiffness_N_per_m
TH = NOM.theta


# ------------------------------------------------------------------ jets


def test_jets_follow_the_product_rule_of_known_functions():
    """sin·exp at t: value, first and second derivative (d/dt (sin eᵗ) = (sin+cos) eᵗ,
    d²/dt² = 2 cos eᵗ); jet_lin is linear in each jet; jet_shift drops one order."""
    t = 0.7
    s = (math.sin(t), math.cos(t), -math.sin(t))
    e = (math.exp(t), math.exp(t), math.exp(t))
    prod = py_func(jet_mul)(s, e)
    assert prod == pytest.approx(
        (math.sin(t) * math.exp(t), (math.sin(t) + math.cos(t)) * math.exp(t), 2 * math.cos(t) * math.exp(t))
    )
    lin = py_func(jet_lin)(s, 2.0, e, -3.0)
    assert lin == pytest.approx(tuple(2 * a - 3 * b for a, b in zip(s, e)))
    assert py_func(jet_shift)(s) == (s[1], s[2], 0.0)


def test_jet_mul_matches_finite_differences():
    f = lambda t: (t**3, 3 * t**2, 6 * t)  # noqa: E731
    g = lambda t: (math.cos(2 * t), -2 * math.sin(2 * t), -4 * math.cos(2 * t))  # noqa: E731
    t, h = 0.3, 1e-4
    val = lambda t: f(t)[0] * g(t)[0]  # noqa: E731
    d1 = (val(t + h) - val(t - h)) / (2 * h)
    d2 = (val(t + h) - 2 * val(t) + val(t - h)) / h**2
    assert py_func(jet_mul)(f(t), g(t)) == pytest.approx((val(t), d1, d2), rel=1e-6)


# ------------------------------------------------------------------ PI


def test_pi_law_is_the_hand_computed_increment():
    """u_k = K_p e_k + K_I (Σe + e_k), e = F_r − F."""
    kp, ki, s = 8e-4, 2.5e-2, 120.0
    u, new_sum = py_func(pi_law)(1000.0, 1500.0, s, kp, ki)
    assert new_sum == 620.0
    assert u == pytest.approx(kp * 500.0 + ki * 620.0)
    # the uniform law passes the unused slots through and traces Σe
    law = py_func(pi_control)
    out = law(1000.0, 0.0, 0.0, 0.0, 0.0, 1500.0, 0.0, 0.0, 0.0, s, 7.0, 9.0, (kp, ki), NOM.vector())
    assert out == pytest.approx((u, 620.0, 7.0, 9.0, 620.0))


def test_pi_memory_scale_is_full_scale_voltage_over_ki():
    scale = pi_memory_scales({"kp": 1e-5, "ki": 1e-3}, NOM, 5e4)
    assert scale == [pytest.approx(NOM.valve_max_input_V / 1e-3)]
    assert pi_memory_scales({"kp": 1e-5, "ki": 0.0}, NOM, 5e4) == [5e4]
    assert PI.inverts_valve is False and PI.n_memory == 1


# ------------------------------------------------------------------ RASMC


SURFACE = dict(c1=300.0, c2=200.0, k1b=9e4, k2b=300.0)


def test_rasmc_sliding_variable_and_its_rate_terms_by_hand():
    x1, x2, x3, vd, ad = 2000.0, 1e-3, 2e6, 2e-4, 0.1
    fr, dfr, ddfr, dddfr = 2100.0, 50.0, 3.0, 0.2
    c1, c2, k1b, k2b = SURFACE.values()
    th1, th2, th3, th4, th5, th6 = TH
    sigma, f, k0, k1, k2, k3 = py_func(rasmc_surface)(
        x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, c1, c2, k1b, k2b, KF, *TH
    )
    acc = th1 * x3 - th2 * x2 - th3 * x1
    e1, e1d, e1dd = x1 - fr, KF * (x2 + vd) - dfr, KF * (acc + ad) - ddfr
    a1, a0 = c1 + c2 + k2b, k1b + k2b * c1 + c1 * c2
    assert sigma == pytest.approx(e1dd + a1 * e1d + a0 * e1)
    jerk = th1 * (-th4 * x2 - th5 * x3) - th2 * acc - th3 * KF * (x2 + vd)  # F''' without Q_L, ẍ_d'
    assert f == pytest.approx(KF * jerk - dddfr + a1 * e1dd + a0 * e1d)
    assert (k0, k1, k2, k3) == pytest.approx((KF * th1 * th6, a0 - KF * th3, KF * (a1 - th2), KF * th1))
    assert rasmc_kappa_squared({"c1": c1, "c2": c2, "k1_bar": k1b, "k2_bar": k2b}) == pytest.approx(
        {"eps1": k1**2, "eps2": k2**2, "eps3": k3**2}
    )


def test_rasmc_flow_puts_the_surface_rate_on_the_reaching_law():
    """κ0 Q_L + f + Σκi Υ̂i = −h (σ + β sat(σ/φ)) (eq. 55), and Υ̂i += T_s εi κi σ."""
    state = (2000.0, 1e-3, 2e6, 2e-4, 0.1, 2100.0, 50.0, 3.0, 0.2)
    y = (0.3, -0.2, 0.1)
    h, beta, phi, eps = 10.0, 1e3, 1e7, (1e-12, 1e-19, 1e-3)
    ts = NOM.sample_period_s
    sigma, f, k0, k1, k2, k3 = py_func(rasmc_surface)(*state, *SURFACE.values(), KF, *TH)
    ql, y1, y2, y3, s_out = py_func(rasmc_law)(*state, *y, h, beta, *SURFACE.values(), *eps, phi, KF, *TH, ts)
    sat = max(-1.0, min(1.0, sigma / phi))
    assert k0 * ql + f + k1 * y[0] + k2 * y[1] + k3 * y[2] == pytest.approx(-h * (sigma + beta * sat))
    assert s_out == sigma
    assert (y1, y2, y3) == pytest.approx(
        (y[0] + ts * eps[0] * k1 * sigma, y[1] + ts * eps[1] * k2 * sigma, y[2] + ts * eps[2] * k3 * sigma)
    )
    assert RASMC.inverts_valve


# ------------------------------------------------------------------ ABC


def test_abc_first_virtual_control_and_its_jet_derivative_by_hand():
    """α1 = (−k1 z1 − k_f ẋ_d + Ḟ_r)/k_f and α̇1 = (−k1 ż1 − k_f ẍ_d + F̈_r)/k_f, ż1 = k_f(ẋ_p+ẋ_d) − Ḟ_r."""
    x1, x2, x3, vd, ad = 2000.0, 1e-3, 2e6, 2e-4, 0.1
    fr, dfr, ddfr, dddfr = 2100.0, 50.0, 3.0, 0.2
    k1, k2 = 300.0, 300.0
    th1, th2, th3 = TH[0], TH[1], TH[2]
    z1, z2, a1, _ = py_func(abc_virtual_controls)(
        x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, th2, 0.0, k1, k2, KF, 1.0, KF, th1, th3
    )
    assert z1 == x1 - fr
    z1_dot = KF * (x2 + vd) - dfr
    assert a1[0] == pytest.approx((-k1 * z1 - KF * vd + dfr) / KF)
    assert a1[1] == pytest.approx((-k1 * z1_dot - KF * ad + ddfr) / KF)
    assert z2 == pytest.approx(KF * (x2 - a1[0]))
    # the estimates start at the nominal θ2, θ4, θ5
    assert py_func(abc_initial_memory)(NOM.vector()) == (TH[1], TH[3], TH[4])
    assert ABC.n_memory == 3


# ------------------------------------------------------------------ the valve command


def test_valve_command_inverts_the_valve_for_a_flow_law():
    """RASMC outputs Q_L: the command voltage, through the valve model, delivers that flow."""
    from ehfls_tune.control import get_controller

    ctrl = get_controller("rasmc")
    g = ctrl.vector(ctrl.resolve("paper"))
    nom = NOM.vector()
    meas = (2000.0, 1e-4, 1e6, 0.0, 0.0)
    ref = (2050.0, 10.0, 0.0, 0.0)
    u, memory = valve_command(ctrl, py_func, *meas, ref, (0.0, 0.0, 0.0), g, nom)
    ql = py_func(ctrl.law)(*meas, *ref, 0.0, 0.0, 0.0, g, nom)[0]
    p = NOM
    delivered = py_func(valve_flow)(
        u, meas[2], p.rated_flow_m3_per_s, p.valve_max_input_V, p.supply_pressure_Pa, p.rated_pressure_drop_Pa
    )
    assert delivered == pytest.approx(ql, rel=1e-9)
    assert len(memory) == 3


def test_valve_command_passes_a_voltage_law_through_and_keeps_memory_length():
    g = PI.vector({"kp": 1e-4, "ki": 1e-3})
    u, memory = valve_command(
        PI, py_func, 100.0, 0.0, 0.0, 0.0, 0.0, (200.0, 0, 0, 0), (5.0,), g, NOM.vector()
    )
    assert u == pytest.approx(1e-4 * 100.0 + 1e-3 * 105.0)
    assert memory == (105.0,)


# ------------------------------------------------------------------ Controller and gains


def test_controller_refuses_bad_output_and_too_many_memory_states():
    spec = dict(name="x", title="x", gains=(GainSpec("k", "1", 0.1, 1.0),))
    with pytest.raises(GainError, match=r"controller 'x': output='torque'; allowed: voltage, flow"):
        Controller(**spec, output="torque")
    many = tuple(MemoryState(f"m{i}", "1", f"t{i}", f"c{i}") for i in range(N_MEMORY + 1))
    with pytest.raises(
        GainError, match=rf"controller 'x' has {N_MEMORY + 1} memory states; at most {N_MEMORY}"
    ):
        Controller(**spec, memory=many)


def test_relays_are_dropped_unless_a_boundary_layer_smooths_them():
    c = Controller(
        name="r",
        title="r",
        gains=(GainSpec("beta", "1", 0.1, 1.0), GainSpec("phi", "1", 0.1, 1.0)),
        relays=(Relay("beta", boundary_layer="phi", note="relay beta={value:g} dropped"),),
    )
    assert c.without_relays({"beta": 2.0, "phi": 0.0}) == {"beta": 0.0, "phi": 0.0}
    assert c.relay_notes({"beta": 2.0, "phi": 0.0}) == ["relay beta=2 dropped"]
    assert c.without_relays({"beta": 2.0, "phi": 0.5}) == {"beta": 2.0, "phi": 0.5}
    assert c.scales({"beta": 1.0, "phi": 0.0}, NOM, 1.0) == []
    with pytest.raises(GainError, match="controller 'r' has no Q-matrix constraint"):
        c.q_gains({})


def test_gain_spec_resolve_errors_name_the_gain_and_range():
    with pytest.raises(
        GainError, match=r"missing gain 'ki' for controller 'pi'.*search range 1e-09\.\.0\.01"
    ):
        PI.resolve(None, {"kp": 1e-4})
    with pytest.raises(GainError, match=r"unknown gain 'kd' for controller 'pi'; allowed: kp, ki"):
        PI.resolve(None, {"kp": 1e-4, "ki": 1e-4, "kd": 1.0})
    for bad in (-1.0, float("nan"), "x"):
        with pytest.raises(GainError, match=r"gain kp=.* for controller 'pi' .*allowed: finite values >= 0"):
            check_gain_value("pi", "kp", bad)
    assert PI.resolve("paper") == {"kp": 0.0008, "ki": 0.025}
    assert np.array_equal(PI.matrix(np.array([[1.0, 2.0]])), [[1.0, 2.0]])
