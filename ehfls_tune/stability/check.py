"""All stability checks of one gain set in one JSON-ready dict (``ehfls-tune check``).

* Controllers with a Q matrix (``Controller.q_margin_gains``; RASMC): the continuous-time
  Q-matrix margin (docs/model.md §5, paper eq. 49–51) by eigenvalues (:mod:`ehfls_tune.stability.q_matrix`) and by the LMI
  (:mod:`ehfls_tune.stability.q_lmi`).
* Every controller: the sampled-data certificate of the 1 kHz loop
  (:mod:`ehfls_tune.stability.certificate`): spectral radii of the linearised
  one-sample map over the parameter-box vertices × operating forces, and a common
  quadratic Lyapunov function (LMI).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..control import get_controller
from ..model.parameters import PAPER_PARAMETERS, PlantParameters
from .certificate import sampled_data_certificate
from .delay import check_delay, timing_dict
from .margins import margins_of
from .q_lmi import q_margin_lmi
from .q_matrix import q_margin

__all__ = ["check_gains"]


def finite_or_none(x: float | None) -> float | None:
    """Plain float, or None when absent or non-finite (strict JSON)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def check_gains(
    controller: str,
    gains: Mapping[str, float],
    options: Mapping[str, str] | None = None,
    nominal: PlantParameters = PAPER_PARAMETERS,
    *,
    lmi: bool = True,
    delay_samples: int = 0,
    **certificate_kwargs,
) -> dict:
    """Stability report of one gain set.

    Parameters
    ----------
    controller : a registered controller (``pi``, ``abc``, ``rasmc``, …).
    gains : gain dict (validated; optional gains may be absent).
    options : controller options.
    nominal : the controller's nominal plant (the uncertainty box is taken around it).
    lmi : also search the common quadratic Lyapunov function (≈ 0.1–0.5 s).
    delay_samples : samples of computation delay of the loop checked (docs/model.md §5).
    certificate_kwargs : passed to :func:`~ehfls_tune.stability.certificate.sampled_data_certificate`
        (``operating_forces``, ``uncertainty``, ``n_sub``, ``rho``, …).

    Returns
    -------
    dict (JSON-serialisable; numbers are floats, non-finite ones None except
    ``spectral_radius_max``, which is always a float and may be ``inf``):

    ``controller``, ``gains``, ``options``;
    ``q_margin`` (λ_min(Q), eigvalsh), ``q_margin_lmi`` (the LMI's, polished),
    ``q_positive_definite``, ``q_solver``, ``q_status`` — None without a Q matrix (PI, ABC);
    ``sampled_data_certified`` (every vertex × force linearisation has spectral radius
    < 1, unsaturated), ``spectral_radius_max``, ``spectral_radii`` (list of
    ``{vertex, force_N, rho}``), ``worst_vertex`` (``"<label> at F0=<N> N"``),
    ``worst_force_N``, ``neutral_modes`` (removed memory modes, max per point),
    ``lmi_certified``, ``rho_lmi``, ``lmi_status``, ``lmi_solve_time_s``, ``notes``,
    ``reason`` (why not certified, e.g. "non-finite Jacobian at 51 of 51 points"; None if
    certified); ``timing`` (the loop's timing dict), ``delay_samples``; the margins of
    :func:`~ehfls_tune.stability.margins.margins_of` — ``gain_margin_dB``,
    ``gain_margin_low_dB``, ``phase_margin_deg``, ``delay_margin_samples``, ``crossover_Hz``
    (None where not defined or unlimited), ``margins_valid``, ``margin_worst``.
    """
    spec = get_controller(controller)
    g = spec.resolve(None, gains)
    opts = spec.resolve_options(None, options)
    rep: dict = {
        "controller": spec.name,
        "gains": dict(g),
        "options": dict(opts),
        "q_margin": None,
        "q_margin_lmi": None,
        "q_positive_definite": None,
        "q_solver": None,
        "q_status": None,
    }
    if spec.has_q_margin:
        qg = spec.q_gains(g)
        with np.errstate(all="ignore"):  # extreme gains: overflow → a verdict, quietly
            qc = q_margin_lmi(*qg)
            margin = q_margin(*qg)
        rep.update(
            q_margin=finite_or_none(margin),
            q_margin_lmi=finite_or_none(qc.margin),
            q_positive_definite=bool(qc.positive_definite),
            q_solver=qc.solver,
            q_status=qc.status,
        )
    k = check_delay(delay_samples)
    cert = sampled_data_certificate(spec, g, opts, nominal, lmi=lmi, delay_samples=k, **certificate_kwargs)
    kw = {x: v for x, v in certificate_kwargs.items() if x not in ("rho",)}
    with np.errstate(all="ignore"):
        mg = margins_of(spec, g, opts, nominal, delay_samples=k, **kw)
    rep.update(
        sampled_data_certified=bool(cert.certified),
        spectral_radius_max=float(cert.spectral_radius_max),
        spectral_radii=[
            {"vertex": v, "force_N": float(f), "rho": finite_or_none(r)} for v, f, r in cert.spectral_radii
        ],
        worst_vertex=f"{cert.worst[0]} at F0={cert.worst[1]:g} N",
        worst_force_N=float(cert.worst[1]),
        neutral_modes=int(cert.neutral_modes),
        lmi_certified=None if cert.lmi_certified is None else bool(cert.lmi_certified),
        rho_lmi=finite_or_none(cert.rho_lmi),
        lmi_status=cert.lmi_status,
        lmi_solve_time_s=float(cert.solve_time_s),
        notes=cert.notes,
        reason=cert.reason or None,
        timing=timing_dict(k),
        delay_samples=k,
        gain_margin_dB=finite_or_none(mg["gain_margin_dB"]),
        gain_margin_low_dB=finite_or_none(mg["gain_margin_low_dB"]),
        phase_margin_deg=finite_or_none(mg["phase_margin_deg"]),
        delay_margin_samples=finite_or_none(mg["delay_margin_samples"]),
        crossover_Hz=finite_or_none(mg["crossover_Hz"]),
        margins_valid=bool(mg["valid"]),
        margin_worst=mg["worst"],
    )
    return rep
