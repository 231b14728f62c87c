"""The controller's valve command at one sample, for any backend.

The sampled-data linearisation (numba and CasADi backends) and the smoothed CasADi
rollout both run one closed-loop sample in Python; this is their one copy of the law
dispatch (the compiled engine runs the same laws in its own lane loops).
"""

from __future__ import annotations

from collections.abc import Sequence

from ..model.parameters import DPR, KF, PS, QR, TH1, TH2, TH3, TH4, TH5, TH6, TS, UMAX


def valve_command(kind: int, fns, x1, x2, x3, vd, ad, ref: Sequence, memory: Sequence,
                  g: Sequence, nom: Sequence):
    """Valve command u_cmd [V] and the controller memory after this sample.

    ``fns`` provides ``pi_law``, ``abc_law``, ``rasmc_law`` and ``flow_to_voltage`` (the
    compiled functions or their :func:`~ehfls_tune.model.symbolic.symbolic` versions);
    x1, x2, x3, vd, ad are the measured F, ẋ_p, P_L, ẋ_d, ẍ_d; ``ref`` = (F_r, Ḟ_r, F̈_r,
    F_r'''); ``memory`` the controller memory (PI: Σe first; ABC: θ̂2, θ̂4, θ̂5; RASMC:
    Υ̂1..3), returned with the same length; ``g`` the engine gain vector; ``nom`` the
    nominal parameter vector.
    """
    fr, dfr, ddfr, dddfr = ref
    if kind == 0:
        ucmd, integral = fns.pi_law(x1, fr, memory[0], g[0], g[1])
        return ucmd, (integral,) + tuple(memory[1:])
    if kind == 1:
        ql, m0, m1, m2, _, _, _ = fns.abc_law(
            x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, memory[0], memory[1], memory[2], *g[:11],
            nom[KF], nom[TH1], nom[TH3], nom[TH6], nom[TS])
    else:
        ql, m0, m1, m2, _ = fns.rasmc_law(
            x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, memory[0], memory[1], memory[2], *g[:10],
            nom[KF], nom[TH1], nom[TH2], nom[TH3], nom[TH4], nom[TH5], nom[TH6], nom[TS])
    ucmd = fns.flow_to_voltage(ql, x3, nom[QR], nom[UMAX], nom[PS], nom[DPR])
    return ucmd, (m0, m1, m2)
