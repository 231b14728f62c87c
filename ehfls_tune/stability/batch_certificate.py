"""The sampled-data certificate of many gain sets at once, and as a constraint g ≤ 0.

:func:`certificate_points` / :func:`sampled_data_certificates` / :func:`certificate_constraint`
compute the same equilibria, Jacobians (complex step instead of CasADi) and minimal parts for
many gain sets at once (:mod:`ehfls_tune.stability.batch`); the per-point code of
:mod:`~ehfls_tune.stability.certificate` is their reference.  Both paths stop at
:data:`MAX_NEWTON` iterations and never hand a non-finite or > ``A_LIMIT`` Jacobian to
LAPACK, so every finite gain set gets a verdict.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..control import ControllerSpec, get_controller
from ..model.parameters import PAPER_PARAMETERS, PlantParameters
from ..model.scenarios import DEFAULT_UNCERTAINTY, Scenario
from ..sim.point_threads import stacked
from .batch_map import jacobian_in_range
from .certificate import (
    SampledDataCertificate,
    assemble,
    certificate_setup,
    gains_beyond_numeric_range,
    minimal_and_radius,
    sampled_data_certificate,
)
from .delay import check_delay, closed_loop, delayed_minimal, reduce_memory, scaled_open_loop
from .linearise import MAX_NEWTON, Linearisation, linearisation_gains, state_scales
from .sample_map import N_PLANT, PLANT_NAMES

__all__ = ["certificate_points", "sampled_data_certificates", "certificate_constraint"]


def certificate_points(
    controller: str | ControllerSpec,
    gains: Sequence[Mapping[str, float]],
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    *,
    full_radius: bool = True,
    scenario: Scenario = Scenario(),
    operating_forces: Sequence[float] | None = None,
    uncertainty: Mapping[str, tuple[float, float]] = DEFAULT_UNCERTAINTY,
    include_nominal: bool = True,
    plants: Sequence[tuple[str, PlantParameters]] | None = None,
    n_sub: int = 10,
    tol: float = 1e-9,
    delay_samples: int = 0,
    split: bool = False,
) -> dict:
    """Every gain set × true plant × operating force linearised in one batched pass
    (:mod:`ehfls_tune.stability.batch`).

    ``delay_samples`` k > 0: the radii are those of the loop with k samples of computation
    delay (:mod:`~ehfls_tune.stability.delay`; same operating points and memory
    subspaces).  ``split`` (always when k > 0): also ``B_u`` (S, V, F, 3) and ``K``
    (S, V, F, n), the loop broken at the valve (NaN where the Jacobian is out of range).

    Returns a dict: ``vertices`` (labels), ``forces`` [N]; arrays of shape (S, V, F):
    ``rho`` (minimal part), ``rho_full`` (whole A; NaN unless ``full_radius``), ``neutral`` (removed modes), ``u_cmd`` [V] (real
    gains), ``saturated``, ``converged``, ``in_range`` (Jacobian finite and ≤ A_LIMIT),
    ``residual``, ``iterations``; (S, V, F, n): ``state``, ``scale``; (S, V, F, n, n):
    ``A`` (SI units).  With a delay also ``loop``: the minimal open loop of each point
    (``A``, ``B``, ``K`` scaled, memory in the kept subspace) and ``poles``, the
    eigenvalues of its closed loop with the delay (NaN where not linearisable), which the
    margins reuse.
    """
    from .batch import linearise_points
    from .batch_map import map_and_jacobian
    from .batch_minimal import minimal_radii

    if isinstance(gains, Mapping):
        gains = [gains]
    spec = get_controller(controller)
    k = check_delay(delay_samples)
    if int(n_sub) < 1:
        raise ValueError(f"n_sub={n_sub}; allowed: integers >= 1")
    if not gains:
        raise ValueError("no gain sets")
    _, _, forces, vertices, _ = certificate_setup(
        spec, gains[0], nominal, scenario, operating_forces, uncertainty, include_nominal, plants
    )
    resolved = [spec.resolve(None, g) for g in gains]
    f_scale = max(1e3, max(abs(f) for f in forces))
    S, V, F = len(resolved), len(vertices), len(forces)
    n = N_PLANT + spec.n_memory
    lin_sets = [linearisation_gains(spec, g) for g in resolved]
    full = spec.matrix(np.array([list(g.values()) for g in resolved]), options)
    lin = spec.matrix(np.array([list(g.values()) for g in lin_sets]), options)
    true = np.stack([p.vector() for _, p in vertices])
    g_full, g_lin = np.repeat(full, V * F, axis=0), np.repeat(lin, V * F, axis=0)
    scale = np.repeat(np.stack([state_scales(spec, g, nominal, f_scale) for g in resolved]), V * F, axis=0)
    t = np.tile(np.repeat(true, F, axis=0), (S, 1))
    f0 = np.tile(np.asarray(forces, dtype=float), S * V)
    nom = nominal.vector()
    with np.errstate(all="ignore"):
        pts = linearise_points(spec, g_lin, nom, t, f0, scale, int(n_sub), tol, MAX_NEWTON, bool(k or split))
        _, _, ucmd = map_and_jacobian(
            spec, pts["state"], f0, g_full, nom, t, int(n_sub), scale, np.zeros(f0.size, dtype=bool)
        )
        at = pts["A"] / scale[:, :, None] * scale[:, None, :]
    ok = pts["in_range"]
    m = n - N_PLANT
    rho, rho_full = np.full(f0.size, np.inf), np.full(f0.size, np.inf)
    neutral = np.zeros(f0.size, dtype=int)
    proj = np.full((f0.size, m, m), np.nan)
    mr = minimal_radii(
        at[ok],
        tol,
        full_radius and not k,
        {key: pts[key][ok] for key in ("unobservable", "controllable", "have")},
        radius=not k,  # with a delay: the delayed loop's radii below
    )
    rho[ok], rho_full[ok], neutral[ok], proj[ok] = mr["rho"], mr["rho_full"], mr["neutral"], mr["projector"]
    bu, kk = np.full((f0.size, N_PLANT), np.nan), np.full((f0.size, n), np.nan)
    if k or split:  # from Newton's last pass (the returned state, gains with the relays dropped)
        bu_ok, k_ok = pts["B_u"][ok], pts["K"][ok]
        bu[ok], kk[ok] = bu_ok, k_ok
    loop = None
    if k:
        rho[ok], rho_full[ok], loop_ok = _delayed_radii(
            pts["A"][ok], bu_ok, k_ok, scale[ok], nominal.valve_max_input_V, proj[ok], k, full_radius
        )
        loop = _scatter(ok, loop_ok)
    shape = (S, V, F)
    out = dict(
        vertices=[v for v, _ in vertices],
        forces=tuple(forces),
        rho=rho.reshape(shape),
        rho_full=rho_full.reshape(shape),
        neutral=neutral.reshape(shape),
        u_cmd=ucmd.reshape(shape),
        saturated=(~np.isfinite(ucmd) | (np.abs(ucmd) >= nominal.valve_max_input_V)).reshape(shape),
        converged=pts["converged"].reshape(shape),
        in_range=ok.reshape(shape),
        residual=pts["residual"].reshape(shape),
        iterations=pts["iterations"].reshape(shape),
        state=pts["state"].reshape(shape + (n,)),
        scale=scale.reshape(shape + (n,)),
        A=pts["A"].reshape(shape + (n, n)),
        projector=proj.reshape(shape + (m, m)),
        B_u=bu.reshape(shape + (N_PLANT,)),
        K=kk.reshape(shape + (n,)),
        delay_samples=k,
    )
    if loop is not None:
        out["loop"] = {key: v.reshape(shape + v.shape[1:]) for key, v in loop.items()}
    return out


def _scatter(ok: np.ndarray, parts: dict) -> dict:
    """Arrays over the points in ``ok`` spread to all points (NaN elsewhere)."""
    out = {}
    for key, v in parts.items():
        full = np.full((ok.size,) + v.shape[1:], np.nan, dtype=v.dtype)
        full[ok] = v
        out[key] = full
    return out


def memory_basis(projector: np.ndarray) -> np.ndarray:
    """Orthonormal basis of the kept memory subspaces (…, m, m) from their projectors, the
    columns outside the subspace zero (they add decoupled zero modes)."""
    if projector.shape[-1] == 0:
        return projector.copy()
    w, v = np.linalg.eigh(projector)
    return v * (w > 0.5)[..., None, :]


def _delayed_radii(A, bu, kk, scale, u_scale, proj, k, full_radius):
    """(ρ of the minimal part, ρ of the whole loop or NaN, the minimal open loop) with k
    samples of delay.  The open loop: ``A``, ``B``, ``K`` (scaled, memory reduced to the
    kept subspace: :func:`~.delay.reduce_memory`) and ``poles``, the eigenvalues of its
    closed loop with the delay (NaN where that matrix is out of range), which the margins
    reuse (:func:`~.margins.loop_margins`)."""
    a, b, c = scaled_open_loop(A, bu, kk, scale, u_scale)
    with np.errstate(all="ignore"):
        ar, br, cr = reduce_memory(a, b, c, memory_basis(proj))
        red = closed_loop(ar, br, cr, k)
        fine = jacobian_in_range(red)
        rho = np.full(len(A), np.inf)
        poles = np.full(red.shape[:2], np.nan, dtype=complex)
        if fine.any():
            poles[fine] = stacked(np.linalg.eigvals, red[fine])
            rho[fine] = np.max(np.abs(poles[fine]), axis=1)
        rho_full = np.full(len(A), np.nan)
        if full_radius:
            full = closed_loop(a, b, c, k)
            fine = jacobian_in_range(full)
            rho_full[:] = np.inf
            if fine.any():
                rho_full[fine] = np.max(np.abs(np.linalg.eigvals(full[fine])), axis=1)
    return rho, rho_full, dict(A=ar, B=br, K=cr, poles=poles)


def sampled_data_certificates(
    controller: str | ControllerSpec,
    gains: Sequence[Mapping[str, float]],
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    *,
    lmi: bool = True,
    rho: float | None = None,
    tol: float = 1e-9,
    **kwargs,
) -> list[SampledDataCertificate]:
    """:func:`sampled_data_certificate` of many gain sets, the equilibria and Jacobians of
    all points computed in one batched pass (:func:`certificate_points`; ``kwargs``:
    ``scenario``, ``operating_forces``, ``uncertainty``, ``include_nominal``, ``plants``,
    ``n_sub``).  The minimal parts (with their bases, for notes and the LMI) are then
    taken per point."""
    if isinstance(gains, Mapping):
        gains = [gains]
    spec = get_controller(controller)
    pts = certificate_points(spec, gains, options, nominal, tol=tol, **kwargs)
    vertices = pts["vertices"]
    k = pts["delay_samples"]
    names = PLANT_NAMES + spec.memory_names
    out = []
    for s, g in enumerate(gains):
        full = spec.resolve(None, g)
        results = []
        for v, label in enumerate(vertices):
            for kf, f0 in enumerate(pts["forces"]):
                lin = Linearisation(
                    pts["A"][s, v, kf],
                    pts["state"][s, v, kf],
                    pts["scale"][s, v, kf],
                    float(f0),
                    float(pts["u_cmd"][s, v, kf]),
                    bool(pts["saturated"][s, v, kf]),
                    float(pts["residual"][s, v, kf]),
                    bool(pts["converged"][s, v, kf]),
                    names,
                )
                with np.errstate(all="ignore"):
                    if k and np.isfinite(pts["rho"][s, v, kf]):
                        split = (pts["B_u"][s, v, kf], pts["K"][s, v, kf])
                        umax = nominal.valve_max_input_V
                        delayed = delayed_minimal(lin.A, *split, lin.scale, umax, k, tol)
                        results.append((label, float(f0), lin) + delayed)
                    else:
                        results.append((label, float(f0), lin) + minimal_and_radius(lin.scaled_A, tol))
        out.append(
            assemble(spec, full, vertices, pts["forces"], results, lmi=lmi, rho=rho, tol=tol, delay_samples=k)
        )
    return out


def certificate_constraint(
    controller: str | ControllerSpec,
    gains: Sequence[Mapping[str, float]],
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    *,
    margin: float = 1e-9,
    lmi: bool = False,
    reference: bool = False,
    **kwargs,
) -> np.ndarray:
    """Constraint values g (n,) for a list of gain sets, g ≤ 0 feasible.

    g = spectral_radius_max − 1 + ``margin`` (worst point of the certificate); g = +1 if
    an operating point is saturated, has no equilibrium or no finite Jacobian, or
    (``lmi=True``) no common Lyapunov function is found.  All gain sets × 17 plants ×
    3 forces are linearised in one batched pass (:func:`certificate_points`, ≈ 1–2 ms
    per gain set at batch 64; the LMI, if asked for, is solved per gain set);
    ``reference=True`` loops over :func:`sampled_data_certificate` instead (CasADi, ≈ 0.1 s
    per gain set).  Keyword arguments go to the certificate (operating forces, plants, …).
    """
    if isinstance(gains, Mapping):
        gains = [gains]
    if len(gains) == 0:
        return np.empty(0)
    if reference:
        return np.array(
            [
                _constraint_value(
                    _reference_or_none(controller, g, options, nominal, lmi, kwargs),
                    margin,
                    lmi,
                    bool(gains_beyond_numeric_range(controller, g)),
                )
                for g in gains
            ]
        )
    if lmi:
        certs = sampled_data_certificates(controller, gains, options, nominal, lmi=True, **kwargs)
        return np.array(
            [
                _constraint_value(c, margin, lmi, bool(gains_beyond_numeric_range(controller, g)))
                for c, g in zip(certs, gains)
            ]
        )
    pts = certificate_points(controller, gains, options, nominal, full_radius=False, **kwargs)
    return radius_constraint(controller, gains, pts, margin)


def radius_constraint(controller, gains: Sequence[Mapping[str, float]], pts: dict, margin: float = 1e-9):
    """g = ρ_max − 1 + ``margin`` per gain set from :func:`certificate_points`' dict, +1 (at
    least) where a point is saturated, has no equilibrium or no finite Jacobian, or a gain is
    beyond the numerical range."""
    with np.errstate(all="ignore"):
        value = np.max(pts["rho"], axis=(1, 2)) - 1.0 + margin
    bad = np.any(pts["saturated"] | ~pts["converged"] | ~pts["in_range"], axis=(1, 2))
    bad |= np.array([bool(gains_beyond_numeric_range(controller, g)) for g in gains])
    value = np.where(np.isfinite(value), value, 1.0)
    return np.where(bad, np.maximum(value, 1.0), value)


def _reference_or_none(controller, g, options, nominal, lmi, kwargs):
    try:
        with np.errstate(all="ignore"):
            return sampled_data_certificate(controller, g, options, nominal, lmi=lmi, **kwargs)
    except (np.linalg.LinAlgError, ArithmeticError, ValueError):
        return None  # not certifiable, never a crash


def _constraint_value(
    cert: SampledDataCertificate | None, margin: float, lmi: bool, huge: bool = False
) -> float:
    if cert is None:
        return 1.0
    value = cert.spectral_radius_max - 1.0 + margin
    if not math.isfinite(value):
        value = 1.0
    if any(p.saturated or not p.converged or not p.jacobian_in_range for p in cert.points):
        value = max(value, 1.0)
    if lmi and not cert.lmi_certified:
        value = max(value, 1.0)
    if huge:  # a gain beyond the numerical range
        value = max(value, 1.0)
    return float(value)
