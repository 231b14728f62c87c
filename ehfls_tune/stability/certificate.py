"""Sampled-data certificate of one gain set: the 1 kHz closed loop linearised over the
uncertainty vertices × operating forces (docs/model.md §5).

The map is :mod:`~ehfls_tune.stability.sample_map`, the operating points and Jacobians
:mod:`~ehfls_tune.stability.linearise`, the neutral modes
:mod:`~ehfls_tune.stability.minimal`, the common Lyapunov function
:mod:`~ehfls_tune.stability.lyapunov`; the batched path for many gain sets
:mod:`~ehfls_tune.stability.batch_certificate`.

Per true plant (the 2⁴ vertices of the B_p, C_ip, β_e, m_p box of
:data:`~ehfls_tune.model.scenarios.DEFAULT_UNCERTAINTY`, plus the nominal plant; the
controller always uses the nominal one) and operating force F0 ∈ {min, mid, max} of the
scenario's reference: the spectral radius of A_min.  ``certified`` ⇔ every point has an
unsaturated equilibrium and spectral radius < 1 − ``tol``.

Then, optionally, a common quadratic Lyapunov function per group of points that
share the same minimal memory subspace (:mod:`~ehfls_tune.stability.lyapunov`);
``lmi_certified`` ⇔ its verified ρ < 1 for every group.

Scope: local (small-signal) stability of the held-reference equilibria; A depends
nonlinearly on the plant parameters, so the vertex test is a check, not a proof, for
interior plants (pass ``plants=`` to add more).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field

import numpy as np

from ..control import ControllerSpec, get_controller
from ..model.parameters import PAPER_PARAMETERS, PlantParameters
from ..model.scenarios import DEFAULT_UNCERTAINTY, Scenario, reference_signal, sample_times
from .batch_map import A_LIMIT, jacobian_in_range
from .delay import check_delay, delayed_minimal
from .linearise import MAX_NEWTON, Linearisation, linearisation_gains, linearise, state_scales
from .lyapunov import balance, solve_common_lyapunov
from .minimal import MinimalPart, minimal_part
from .sample_map import N_PLANT, one_sample_map, split_fn

__all__ = [
    "operating_forces_of",
    "uncertainty_vertices",
    "OperatingPointResult",
    "SampledDataCertificate",
    "sampled_data_certificate",
    "gains_beyond_numeric_range",
    "GAIN_RANGE_FACTOR",
]


#: short labels of the uncertain parameters (vertex labels)
_SHORT = {
    "viscous_damping_Ns_per_m": "B_p",
    "leakage_m3_per_s_Pa": "C_ip",
    "bulk_modulus_Pa": "beta_e",
    "moving_mass_kg": "m_p",
}


def operating_forces_of(
    scenario: Scenario = Scenario(), nominal: PlantParameters = PAPER_PARAMETERS
) -> tuple[float, float, float]:
    """(min, mid, max) of the scenario's sampled reference force [N], rounded to 1 mN."""
    fr = reference_signal(scenario, sample_times(scenario.duration_s, nominal.sample_period_s))[0]
    lo, hi = float(fr.min()), float(fr.max())
    return tuple(round(v, 3) + 0.0 for v in (lo, 0.5 * (lo + hi), hi))


def uncertainty_vertices(
    nominal: PlantParameters = PAPER_PARAMETERS,
    uncertainty: Mapping[str, tuple[float, float]] = DEFAULT_UNCERTAINTY,
    include_nominal: bool = True,
) -> list[tuple[str, PlantParameters]]:
    """(label, true plant) for the 2^k corners of the multiplicative box (+ nominal)."""
    out = [("nominal", nominal)] if include_nominal else []
    names = list(uncertainty)
    for corner in itertools.product(*(uncertainty[n] for n in names)):
        label = ",".join(f"{_SHORT.get(n, n)}*{f:g}" for n, f in zip(names, corner))
        out.append((label, nominal.scaled(**dict(zip(names, corner)))))
    return out


@dataclass(frozen=True)
class OperatingPointResult:
    """One (true plant, operating force) point of the certificate."""

    vertex: str
    force_N: float
    spectral_radius: float  # of the minimal part
    spectral_radius_full: float  # of the whole A (neutral modes included)
    neutral_modes: tuple[tuple[float, float], ...]  # removed eigenvalues (re, im)
    minimal_order: int
    u_cmd_V: float
    saturated: bool
    equilibrium_residual: float
    converged: bool
    group: int  # LMI group (shared minimal memory subspace)
    jacobian_in_range: bool = True  # scaled A finite and <= A_LIMIT (else not linearisable)


@dataclass(frozen=True)
class SampledDataCertificate:
    """Sampled-data certificate of one gain set (module docstring).

    ``certified``: every point converged to an unsaturated equilibrium and every minimal
    spectral radius is < 1 − tol — local exponential stability of the sampled loop for
    each of these (fixed) plants at each operating force.  ``lmi_certified``: in
    addition one common quadratic Lyapunov function per group (verified ρ < 1): the
    stronger statement that also holds while the plant/operating point changes
    arbitrarily among the points (None: not requested or skipped).  Lightly damped loops
    (e.g. a PI that leaves the hydraulic–mechanical resonance to the plant's own
    damping) are typically stable at every vertex yet have no common P: the LMI is
    conservative, so it is reported separately.

    ``spectral_radii`` lists (vertex label, F0 [N], ρ); ``worst`` the (vertex, F0) of the
    largest ρ; ``rho_lmi`` the verified contraction rate of the common P (max over groups;
    None if not solved or infeasible); ``neutral_modes`` the largest number of removed
    modes at a point; ``solve_time_s`` the LMI wall time (all solves).
    """

    certified: bool
    spectral_radius_max: float
    spectral_radii: tuple[tuple[str, float, float], ...]
    worst: tuple[str, float]
    rho_lmi: float | None
    neutral_modes: int
    lmi_status: str
    solve_time_s: float
    notes: str
    lmi_certified: bool | None = None
    points: tuple[OperatingPointResult, ...] = field(default=(), repr=False)
    #: why not certified, the most basic failure first (non-finite Jacobian, no
    #: equilibrium, saturated command, spectral radius); "" when certified
    reason: str = ""
    #: samples of computation delay of the certified loop (docs/model.md §5)
    delay_samples: int = 0

    def to_dict(self) -> dict:
        d = asdict(self)
        d["spectral_radii"] = [{"vertex": v, "force_N": f, "rho": r} for v, f, r in self.spectral_radii]
        d["worst"] = {"vertex": self.worst[0], "force_N": self.worst[1]}
        d["points"] = [asdict(p) for p in self.points]
        return d


def sampled_data_certificate(
    controller: str | ControllerSpec,
    gains: Mapping[str, float],
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    *,
    scenario: Scenario = Scenario(),
    operating_forces: Sequence[float] | None = None,
    uncertainty: Mapping[str, tuple[float, float]] = DEFAULT_UNCERTAINTY,
    include_nominal: bool = True,
    plants: Sequence[tuple[str, PlantParameters]] | None = None,
    n_sub: int = 10,
    lmi: bool = True,
    rho: float | None = None,
    tol: float = 1e-9,
    delay_samples: int = 0,
) -> SampledDataCertificate:
    """Sampled-data certificate of one gain set over vertices × operating forces.

    Parameters
    ----------
    controller, gains, options, nominal : as for :func:`one_sample_map`.
    scenario : its reference gives the default operating forces (min, mid, max).
    operating_forces : F0 values [N] (overrides ``scenario``).
    uncertainty, include_nominal : the parameter box (factor bounds) whose vertices are
        the true plants, plus the nominal plant.
    plants : explicit (label, true plant) list instead of the box.
    n_sub : RK4 substeps per sample.
    lmi : also search a common quadratic Lyapunov function.
    rho : test the LMI at this ρ only (e.g. 0.999) instead of bisecting for the smallest.
    tol : rank tolerance of the minimal-part decomposition and margin on ρ < 1.
    delay_samples : k samples of computation delay in the loop (:mod:`~ehfls_tune.stability.delay`:
        the state gets the k pending commands; the operating points are the undelayed ones).

    Cost: spectral part ≈ 1 ms per point (17 × 3 points ≈ 50 ms; the first call per
    controller/option builds the CasADi map, ≈ 0.5–1 s, and numba compiles the Python
    entry points once per machine); the LMI ≈ 0.1–0.5 s more.
    """
    spec, full, forces, vertices, scale = certificate_setup(
        controller, gains, nominal, scenario, operating_forces, uncertainty, include_nominal, plants
    )
    k = check_delay(delay_samples)
    lin_gains = linearisation_gains(spec, full)
    results: list[tuple[str, float, Linearisation, MinimalPart, float]] = []
    with np.errstate(all="ignore"):
        for label, true_plant in vertices:
            m_lin = one_sample_map(spec, lin_gains, options, true_plant, nominal, n_sub)
            m_real = one_sample_map(spec, full, options, true_plant, nominal, n_sub)
            split = split_fn(m_lin) if k else None
            for f0 in forces:
                lin = linearise(m_lin, f0, scale, tol=tol)
                ucmd = m_real.command(lin.state, f0)
                lin = Linearisation(
                    lin.A,
                    lin.state,
                    lin.scale,
                    lin.force_N,
                    ucmd,
                    bool(not math.isfinite(ucmd) or abs(ucmd) >= nominal.valve_max_input_V),
                    lin.residual,
                    lin.converged,
                    lin.state_names,
                )
                if k and jacobian_in_range(lin.scaled_A):
                    bu, kk = split(lin.state, f0)
                    umax = nominal.valve_max_input_V
                    results.append((label, f0, lin) + delayed_minimal(lin.A, bu, kk, scale, umax, k, tol))
                else:
                    results.append((label, f0, lin) + minimal_and_radius(lin.scaled_A, tol))
    return assemble(spec, full, vertices, forces, results, lmi=lmi, rho=rho, tol=tol, delay_samples=k)


#: gains above this multiple of their default search bound are outside the numerically
#: meaningful range: products such as γ4·ẋ_p·z3 turn the round-off of the equilibrium
#: (ẋ_p, z3 ≈ 1e-16 of their scale) into O(1) Jacobian entries, so two exact methods disagree
GAIN_RANGE_FACTOR = 1e12


def gains_beyond_numeric_range(controller: str | ControllerSpec, gains: Mapping[str, float]) -> str:
    """'' or the reason why a gain set is not certifiable on numerical grounds (a gain
    above ``GAIN_RANGE_FACTOR`` × its default search bound)."""
    spec = get_controller(controller)
    for gs in spec.gains:
        v = float(gains.get(gs.name, 0.0) or 0.0)
        if v > GAIN_RANGE_FACTOR * gs.high:
            return (
                f"gain {gs.name}={v:g} beyond the numerically meaningful range "
                f"(> {GAIN_RANGE_FACTOR:g} x its search bound {gs.high:g})"
            )
    return ""


def certificate_setup(
    controller, gains, nominal, scenario, operating_forces, uncertainty, include_nominal, plants
):
    """(spec, resolved gains, operating forces, (label, plant) list, state scales)."""
    spec = get_controller(controller)
    full = spec.resolve(None, gains)
    forces = (
        tuple(float(f) for f in operating_forces)
        if operating_forces is not None
        else operating_forces_of(scenario, nominal)
    )
    if not forces:
        raise ValueError("operating_forces is empty")
    vertices = (
        list(plants) if plants is not None else uncertainty_vertices(nominal, uncertainty, include_nominal)
    )
    scale = state_scales(spec, full, nominal, max(1e3, max(abs(f) for f in forces)))
    return spec, full, forces, vertices, scale


def minimal_and_radius(at: np.ndarray, tol: float) -> tuple[MinimalPart, float]:
    """Minimal part and full spectral radius of one scaled A; a Jacobian that is
    non-finite or beyond ``A_LIMIT`` never reaches LAPACK (ρ = inf)."""
    if not jacobian_in_range(at):
        return MinimalPart(at, np.eye(at.shape[0] - N_PLANT), np.zeros(0, dtype=complex)), math.inf
    return minimal_part(at, tol), float(np.max(np.abs(np.linalg.eigvals(at))))


def assemble(
    spec: ControllerSpec,
    full: Mapping[str, float],
    vertices,
    forces,
    results: list[tuple[str, float, Linearisation, MinimalPart, float]],
    *,
    lmi: bool,
    rho: float | None,
    tol: float,
    delay_samples: int = 0,
) -> SampledDataCertificate:
    """The certificate of one gain set from its linearised points (groups, notes, LMI)."""
    notes: list[str] = spec.relay_notes(full)  # the relays the linearisation dropped

    # groups: points sharing the minimal memory subspace get one common P
    groups: list[tuple[np.ndarray, list[int]]] = []
    gid = []
    for i, (_, _, _, mp, _) in enumerate(results):
        for k, (proj, members) in enumerate(groups):
            if proj.shape == mp.projector.shape and np.allclose(proj, mp.projector, atol=1e-6):
                members.append(i)
                gid.append(k)
                break
        else:
            groups.append((mp.projector, [i]))
            gid.append(len(groups) - 1)

    points = []
    for i, (label, f0, lin, mp, rho_full) in enumerate(results):
        ev = np.linalg.eigvals(mp.A_min) if jacobian_in_range(mp.A_min) else np.array([np.inf])
        rho_min = float(np.max(np.abs(ev))) if ev.size else 0.0
        points.append(
            OperatingPointResult(
                vertex=label,
                force_N=f0,
                spectral_radius=rho_min,
                spectral_radius_full=rho_full,
                neutral_modes=tuple((float(z.real), float(z.imag)) for z in mp.neutral),
                minimal_order=int(mp.A_min.shape[0]),
                u_cmd_V=lin.u_cmd_V,
                saturated=lin.saturated,
                equilibrium_residual=lin.residual,
                converged=lin.converged,
                group=gid[i],
                jacobian_in_range=bool(jacobian_in_range(lin.scaled_A)),
            )
        )
    radii = tuple((p.vertex, p.force_N, p.spectral_radius) for p in points)
    iworst = int(np.argmax([p.spectral_radius for p in points]))
    rho_max = points[iworst].spectral_radius
    worst = (points[iworst].vertex, points[iworst].force_N)
    certified = rho_max < 1.0 - tol
    if rho_max >= 1.0 - tol:
        notes.append(f"spectral radius {rho_max:.6g} >= 1 at vertex {worst[0]}, F0={worst[1]:g} N")
    sat = [p for p in points if p.saturated]
    if sat:
        certified = False
        notes.append(
            f"command saturated at {len(sat)} operating point(s), e.g. {sat[0].vertex}, "
            f"F0={sat[0].force_N:g} N (u_cmd={sat[0].u_cmd_V:.4g} V): not linearisable"
        )
    wild = [p for p in points if not p.jacobian_in_range]
    if wild:
        certified = False
        notes.append(
            f"non-finite or out-of-range Jacobian (scaled entry > {A_LIMIT:g} or not a "
            f"number) at {len(wild)} point(s), e.g. {wild[0].vertex}, F0={wild[0].force_N:g} N"
        )
    bad = [p for p in points if not p.converged and p.jacobian_in_range]
    if bad:
        certified = False
        notes.append(
            f"no equilibrium found in {MAX_NEWTON} Newton iterations at {len(bad)} "
            f"point(s), e.g. {bad[0].vertex}, "
            f"F0={bad[0].force_N:g} N (scaled residual {bad[0].equilibrium_residual:.3g})"
        )
    n_pts = len(points)
    huge = gains_beyond_numeric_range(spec, full)
    if huge:
        certified = False
        notes.append(huge)
    reason = (
        ""
        if certified
        else huge
        if huge
        else f"non-finite Jacobian (or scaled entry > {A_LIMIT:g}) at {len(wild)} of {n_pts} points"
        if wild
        else f"equilibrium not found in {MAX_NEWTON} Newton iterations at {len(bad)} of {n_pts} points"
        if bad
        else f"command saturated at {len(sat)} of {n_pts} points"
        if sat
        else f"spectral radius {rho_max:.6g} >= 1 at {worst[0]}, F0={worst[1]:g} N"
    )
    off = max(abs(p.u_cmd_V) for p in points)
    neutral = max(len(p.neutral_modes) for p in points)
    if neutral:
        vals = sorted({(round(re, 12), round(im, 12)) for p in points for re, im in p.neutral_modes})
        notes.append(
            f"removed {neutral} neutral memory mode(s) (max per point); eigenvalues "
            + ", ".join(f"{re:.12g}" + (f"{im:+.3g}j" if im else "") for re, im in vals[:6])
        )
    if len(groups) > 1:
        notes.append(
            f"{len(groups)} LMI groups (minimal memory subspace differs between points, "
            "e.g. a parameter estimate decoupled at P_L = 0): one common P per group"
        )

    rho_lmi: float | None = None
    lmi_ok: bool | None = None
    status = "not requested"
    solve_time = 0.0
    if lmi and rho_max < 1.0 - tol and np.isfinite(rho_max):
        verified, statuses = [], []
        for _, members in groups:
            mats = balance([results[i][3].A_min for i in members])
            lo = max(points[i].spectral_radius for i in members)
            r, st, dt, _ = solve_common_lyapunov(mats, lo, rho)
            solve_time += dt
            statuses.append(st)
            verified.append(r)
        if all(r is not None and r < 1.0 - tol for r in verified):
            rho_lmi = max(verified)  # type: ignore[arg-type]
            status = "optimal"
            lmi_ok = bool(certified)
            if rho is not None and rho_lmi > rho * (1 + 1e-6):
                notes.append(f"LMI at rho={rho:g}: verified rate {rho_lmi:.6g}")
        else:
            status = next(
                (s for r, s in zip(verified, statuses) if r is None or r >= 1.0 - tol), "infeasible"
            )
            if status == "optimal":
                status = "infeasible"
            lmi_ok = False
            notes.append(
                "no common quadratic Lyapunov function found"
                + (f" at rho={rho:g}" if rho is not None else " for any rho < 1")
            )
    elif lmi:
        status = "skipped: spectral radius >= 1"
        lmi_ok = False
    if not lmi:
        notes.append("LMI not requested: spectral-radius test only")
    if delay_samples:
        notes.append(f"loop with {delay_samples} sample(s) computation delay (pending commands in the state)")
    notes.append(
        f"{len(vertices)} plants x {len(forces)} operating forces "
        f"({', '.join(f'{f:g}' for f in forces)} N); max |u_cmd| at rest {off:.3g} V"
    )
    return SampledDataCertificate(
        certified=bool(certified),
        spectral_radius_max=float(rho_max),
        spectral_radii=radii,
        worst=worst,
        rho_lmi=rho_lmi,
        neutral_modes=int(neutral),
        lmi_status=status,
        solve_time_s=float(solve_time),
        notes="; ".join(notes),
        lmi_certified=lmi_ok,
        points=tuple(points),
        reason=reason,
        delay_samples=int(delay_samples),
    )
