"""PI controller (paper §IV.i, docs/model.md §3.1): u_k = K_p e_k + K_I Σ e_j, e = F_r − F."""

from __future__ import annotations

import numpy as np

from ..model.ops import model_function
from ..model.parameters import DPR, PS, QR, UMAX
from .controller import Controller, MemoryState
from .gains import GainSpec

__all__ = ["pi_law", "pi_control", "pi_initial_memory", "pi_rest_memory", "pi_memory_scales", "PI"]


@model_function
def pi_law(x1, fr, integral, kp, ki):
    """u_k = K_p e_k + K_I Σ_{j≤k} e_j with e = F_r − F; returns (u [V], new Σe [N])."""
    e = fr - x1
    integral = integral + e
    return kp * e + ki * integral, integral


@model_function
def pi_control(x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, m0, m1, m2, g, nom):
    """The uniform law (:mod:`.controller`): (u [V], Σe [N], m1, m2, aux = Σe)."""
    u, integral = pi_law(x1, fr, m0, g[0], g[1])
    return u, integral, m1, m2, integral


@model_function
def pi_initial_memory(nom):
    """Σe = 0 at the start of a run."""
    return 0.0, 0.0, 0.0


def pi_rest_memory(f0, x3, q_leak, true, nominal, gains):
    """Σe = u*/K_I: the sum whose voltage u* supplies the true plant's leakage flow at rest."""
    t = true
    drop = np.maximum(t[:, PS] - np.sign(q_leak) * x3, 0.0)  # valve pressure drop
    u_star = np.where(drop > 0, t[:, UMAX] * q_leak / (t[:, QR] * np.sqrt(drop / t[:, DPR])), 0.0)
    ki = gains["ki"]
    return [np.where(ki > 0, u_star / ki, 0.0)]


def pi_memory_scales(gains, nominal, force_scale_N):
    """Σe: u_max/K_I (the sum that gives full-scale voltage; F if K_I = 0)."""
    return [nominal.valve_max_input_V / gains["ki"] if gains["ki"] > 0 else force_scale_N]


PI = Controller(
    name="pi",
    title="PI (paper §IV.i)",
    gains=(
        GainSpec(
            "kp",
            "V/N",
            1e-7,
            1e-2,
            description="proportional gain on the force error e = F_r − F",
            zero="no proportional action",
        ),
        GainSpec(
            "ki",
            "V/N per sample",
            1e-9,
            1e-2,
            description="gain on the per-sample error sum Σe (ki/T_s is the integral gain in V/(N·s))",
            zero="no integral action",
        ),
    ),
    presets={"paper": {"kp": 0.0008, "ki": 0.025}},
    law=pi_control,
    output="voltage",
    memory=(MemoryState("sum_e_N", "N", "error_sum_before_N", "error_sum", "per-sample sum of F_r - F"),),
    initial_memory=pi_initial_memory,
    aux="error_sum_N",
    memory_scales=pi_memory_scales,
    rest_memory=pi_rest_memory,
)
