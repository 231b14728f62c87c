"""The controller's valve command at one sample, for any backend.

The sampled-data linearisation (numba and CasADi backends), the smoothed CasADi rollout
and the C code generator run one closed-loop sample in Python; this is their one copy of
law → valve inversion (the compiled engine runs the same functions in its lane loops).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from ..model.parameters import DPR, PS, QR, UMAX
from ..model.plant import flow_to_voltage
from .controller import N_MEMORY

__all__ = ["valve_command"]


def valve_command(
    controller,
    bind: Callable,
    x1,
    x2,
    x3,
    vd,
    ad,
    ref: Sequence,
    memory: Sequence,
    g: Sequence,
    nom: Sequence,
):
    """Valve command u_cmd [V] and the controller memory after this sample.

    ``controller`` a :class:`~ehfls_tune.control.controller.Controller`; ``bind`` maps a
    registered model function to its backend version (identity for the compiled functions,
    :func:`~ehfls_tune.model.symbolic.symbolic` for CasADi); x1, x2, x3, vd, ad are the
    measured F, ẋ_p, P_L, ẋ_d, ẍ_d; ``ref`` = (F_r, Ḟ_r, F̈_r, F_r'''); ``memory`` the
    controller memory (its ``n_memory`` states, or all :data:`N_MEMORY` slots), returned
    with the same length; ``g`` the
    engine gain vector; ``nom`` the nominal parameter vector.
    """
    fr, dfr, ddfr, dddfr = ref
    n = len(memory)
    m = tuple(memory) + (0.0,) * (N_MEMORY - n)
    out, m0, m1, m2, _ = bind(controller.law)(
        x1, x2, x3, vd, ad, fr, dfr, ddfr, dddfr, m[0], m[1], m[2], g, nom
    )
    if controller.inverts_valve:
        out = bind(flow_to_voltage)(out, x3, nom[QR], nom[UMAX], nom[PS], nom[DPR])
    return out, (m0, m1, m2)[:n]
