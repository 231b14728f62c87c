"""Batched one-sample map and its complex-step Jacobian (numba, every point in one pass).

One numba kernel (a serial ``nogil`` loop, spread over threads by points) runs the engine's
sample (law → flow-to-voltage → non-finite → 0 → clip → ``n_sub`` RK4 substeps).  Φ(ξ)
comes from the engine's own compiled functions (bit-identical to the per-gain map); A
from the same orchestration bound to the
:func:`~ehfls_tune.model.complex_step.complex_version` of those functions: column j is
Im Φ(ξ + i·h·e_j)/h (complex step, exact to round-off), with the law run in every
direction, the RK4 substeps in the three plant directions (x and u moving together)
and once in u alone for the memory columns (chain rule through the held u).

Bounded work: a point whose scaled Jacobian is non-finite or has an entry above
:data:`A_LIMIT` never reaches LAPACK (no endless SVD on 1e300 entries); it is reported as
not converged with ρ = inf.  The reference path applies the same rule.
"""

from __future__ import annotations

import re

import numpy as np

from ..control import get_controller
from ..model.complex_step import complex_version
from ..model.ops import clip, stable_njit
from ..model.parameters import DPR, PS, QR, TS, UMAX
from ..model.plant import flow_to_voltage
from ..model.symbolic import registered_name
from ..sim.point_threads import over_points
from ..sim.sample import finite_command, plant_substeps

__all__ = ["A_LIMIT", "STEP", "map_and_jacobian", "jacobian_in_range"]


N_PLANT = 3
#: largest |entry| of a scaled Jacobian handed to LAPACK; beyond it (or non-finite) the
#: point is not linearisable (the loop amplifies a full-scale state by > 1e100 per sample)
A_LIMIT = 1e100
#: complex-step size relative to the state scale
STEP = 1e-120

_substeps_cx = complex_version(plant_substeps)


def _sample_law(control, to_voltage, finite, saturate, flow_output: bool):
    """The controller's part of one engine sample at rest (ideal sensors, x_d = ẋ_d =
    ẍ_d = 0, reference held at fr), on one backend (the functions passed in): the law of
    :func:`ehfls_tune.control.command.valve_command`, non-finite command → 0, clip.
    The returned function gives (applied u, memory 0..2 after the sample, u_cmd before the clip)."""

    def law(x1, x2, x3, m0, m1, m2, fr, g, nom):
        zero = 0.0 * x1
        out, m0, m1, m2, _ = control(x1, x2, x3, zero, zero, fr, 0.0, 0.0, 0.0, m0, m1, m2, g, nom)
        if flow_output:
            ucmd = to_voltage(out, x3, nom[QR], nom[UMAX], nom[PS], nom[DPR])
        else:
            ucmd = out
        ucmd = finite(ucmd)[0]
        return saturate(ucmd, -nom[UMAX], nom[UMAX]), m0, m1, m2, ucmd

    return law


_KERNELS: dict[tuple, object] = {}


def map_kernel_for(controller):
    """The batched map/Jacobian kernel of ``controller`` (closures over its law and the
    law's complex version; cached on disk like the engine's kernel)."""
    key = (controller.name, id(controller.law), controller.output)
    kernel = _KERNELS.get(key)
    if kernel is None:
        law = controller.law
        tag = f"{controller.name}|{registered_name(law) or law.__qualname__}|{controller.output}"
        kernel = _KERNELS[key] = _build_kernel(law, complex_version(law), controller.inverts_valve, tag)
    return kernel


def _own_file(func, suffix: str):
    """``func`` with a per-controller qualname: one cache index per controller and backend
    (processes compiling different controllers at once never share an index)."""
    func.__qualname__ = f"{func.__qualname__}__{suffix}"
    return func


def _build_kernel(control, control_cx, flow_output: bool, tag: str):
    name = f"ehfls_tune.stability.batch_map.map_kernel_for[{tag}]"
    own = re.sub(r"\W", "_", tag.split("|", 1)[0])
    law_real = stable_njit(name + ".law_real")(
        _own_file(_sample_law(control, flow_to_voltage, finite_command, clip, flow_output), own + "_real")
    )
    law_cx = stable_njit(name + ".law_cx")(
        _own_file(
            _sample_law(
                control_cx,
                complex_version(flow_to_voltage),
                complex_version(finite_command),
                complex_version(clip),
                flow_output,
            ),
            own + "_complex",
        )
    )

    def _map_jacobian_kernel(xi, fr, g, nom, true, n_sub, h, want_jac, nxt, A, ucmd, split, bu, du_out):
        """Φ(ξ) and (want_jac) A by complex steps: the law in every direction, the substeps
        in the plant directions (x and u moving together) and once in u alone, whose
        column, times ∂u/∂memory, gives the plant rows of the memory columns.  ``split``:
        also keep that u column B_u = ∂x⁺/∂u (``bu``) and K = ∂u/∂ξ (``du_out``)."""
        n_pts, n = xi.shape
        dt = nom[TS] / n_sub
        for p in range(n_pts):
            x = np.zeros(6)
            x[:n] = xi[p]
            # Φ(ξ) with the engine's own (real) functions: bit-identical to the real map
            u0, m0, m1, m2, uc = law_real(x[0], x[1], x[2], x[3], x[4], x[5], fr[p], g[p], nom)
            mem = (m0, m1, m2)
            ucmd[p] = uc
            for i in range(N_PLANT, n):
                nxt[p, i] = mem[i - N_PLANT]
            nxt[p, 0], nxt[p, 1], nxt[p, 2], _, _ = plant_substeps(
                x[0], x[1], x[2], 0.0 * x[0], 0.0 * x[0], u0, 0.0, n_sub, dt, true[p]
            )
            if not want_jac[p]:
                continue
            z = np.zeros(6, dtype=np.complex128)
            du = np.zeros(6)
            for j in range(n):
                z[:] = x
                z[j] += 1j * h[p, j]
                u, m0, m1, m2, uc = law_cx(z[0], z[1], z[2], z[3], z[4], z[5], fr[p], g[p], nom)
                mem_c = (m0, m1, m2)
                du[j] = u.imag / h[p, j]
                for i in range(N_PLANT, n):
                    A[p, i, j] = mem_c[i - N_PLANT].imag / h[p, j]
                if j < N_PLANT:
                    x1, x2, x3, _, _ = _substeps_cx(
                        z[0], z[1], z[2], 0.0 * z[0], 0.0 * z[0], u, 0.0, n_sub, dt, true[p]
                    )
                    A[p, 0, j] = x1.imag / h[p, j]
                    A[p, 1, j] = x2.imag / h[p, j]
                    A[p, 2, j] = x3.imag / h[p, j]
            if split:
                du_out[p, :n] = du[:n]
            if n > N_PLANT or split:
                hu = STEP * nom[UMAX]
                z0 = x[0] + 0j
                x1, x2, x3, _, _ = _substeps_cx(
                    z0, x[1] + 0j, x[2] + 0j, 0.0 * z0, 0.0 * z0, u0 + 1j * hu, 0.0, n_sub, dt, true[p]
                )
                for j in range(N_PLANT, n):
                    A[p, 0, j] = x1.imag / hu * du[j]
                    A[p, 1, j] = x2.imag / hu * du[j]
                    A[p, 2, j] = x3.imag / hu * du[j]
                if split:
                    bu[p, 0], bu[p, 1], bu[p, 2] = x1.imag / hu, x2.imag / hu, x3.imag / hu

    return stable_njit(name + ".kernel", nogil=True)(_own_file(_map_jacobian_kernel, own))


def map_and_jacobian(
    controller,
    xi: np.ndarray,
    fr: np.ndarray,
    gains: np.ndarray,
    nominal: np.ndarray,
    true: np.ndarray,
    n_sub: int,
    scale: np.ndarray,
    want_jac: np.ndarray | None = None,
    split: bool = False,
) -> tuple:
    """Φ(ξ), A = ∂Φ/∂ξ (SI units) and u_cmd [V] at P points of ``controller`` (name or object).

    ``xi`` (P, n) states, ``fr`` (P,) held reference [N], ``gains`` (P, n_engine) engine
    gain vectors, ``nominal`` (N_PARAMS,) the controller's parameters, ``true``
    (P, N_PARAMS) the true plants, ``scale`` (P, n) state scales (complex-step size
    ``STEP·scale``).  ``want_jac`` (P,) bool: skip A where False (left NaN).
    ``split``: also return B_u = ∂(F, ẋ_p, P_L)⁺/∂u (P, 3) [SI/V] and K = ∂u/∂ξ (P, n)
    [V/SI] of the applied (clipped) command — the loop broken at the valve
    (:mod:`~ehfls_tune.stability.delay`).
    """
    xi = np.ascontiguousarray(xi, dtype=float)
    n_pts, n = xi.shape
    want = np.ones(n_pts, dtype=np.bool_) if want_jac is None else np.asarray(want_jac, np.bool_)
    nxt = np.empty((n_pts, n))
    A = np.full((n_pts, n, n), np.nan)
    ucmd = np.empty(n_pts)
    bu = np.full((n_pts, N_PLANT), np.nan)
    du = np.full((n_pts, n), np.nan)
    kernel = map_kernel_for(get_controller(controller))
    fr, gains, true = (np.ascontiguousarray(v, dtype=float) for v in (fr, gains, true))
    nominal = np.ascontiguousarray(nominal, dtype=float)
    h = np.ascontiguousarray(STEP * scale, dtype=float)
    over_points(
        lambda s: kernel(
            xi[s],
            fr[s],
            gains[s],
            nominal,
            true[s],
            int(n_sub),
            h[s],
            want[s],
            nxt[s],
            A[s],
            ucmd[s],
            bool(split),
            bu[s],
            du[s],
        ),
        n_pts,
    )
    return (nxt, A, ucmd, bu, du) if split else (nxt, A, ucmd)


def jacobian_in_range(at: np.ndarray) -> np.ndarray:
    """(…) bool: every entry of the scaled Jacobian(s) finite and ≤ :data:`A_LIMIT`."""
    with np.errstate(invalid="ignore"):
        return np.all(np.abs(at) <= A_LIMIT, axis=(-2, -1))
