"""Sampled-data stability certificate: the 1 kHz closed loop linearised (docs/model.md §5).

Compatibility module: the code lives in one module per idea and every name is re-exported
here (old import paths keep working).

* :mod:`~ehfls_tune.stability.sample_map` — the engine's one-sample map and its CasADi Jacobian;
* :mod:`~ehfls_tune.stability.linearise` — operating points (Newton) and the loop linearised there;
* :mod:`~ehfls_tune.stability.minimal` — the minimal part (neutral memory modes removed);
* :mod:`~ehfls_tune.stability.lyapunov` — the common quadratic Lyapunov function (LMI);
* :mod:`~ehfls_tune.stability.certificate` — the certificate of one gain set;
* :mod:`~ehfls_tune.stability.batch_certificate` — many gain sets at once, and the constraint.
"""

from __future__ import annotations

from ..model.parameters import PAPER_PARAMETERS  # noqa: F401  (used through this module)
from .batch_certificate import (  # noqa: F401
    _constraint_value,
    _reference_or_none,
    certificate_constraint,
    certificate_points,
    sampled_data_certificates,
)
from .certificate import (  # noqa: F401
    _SHORT,
    GAIN_RANGE_FACTOR,
    OperatingPointResult,
    SampledDataCertificate,
    _assemble,
    _certificate_setup,
    _minimal,
    gains_beyond_numeric_range,
    operating_forces_of,
    sampled_data_certificate,
    uncertainty_vertices,
)
from .linearise import MAX_NEWTON, Linearisation, _initial_guess, linearisation_gains, linearise, state_scales  # noqa: F401
from .lyapunov import _balance, _solve_common_lyapunov, _verified_rho  # noqa: F401
from .minimal import MinimalPart, _controllable_memory, _orth, _reduce, _unobservable_memory, minimal_part  # noqa: F401
from .sample_map import (  # noqa: F401
    MEMORY_NAMES,
    N_PLANT,
    PLANT_NAMES,
    OneSampleMap,
    _casadi_map,
    _jacobian_fn,
    _resolved,
    one_sample_map,
)

__all__ = [
    "OneSampleMap",
    "one_sample_map",
    "Linearisation",
    "linearise",
    "operating_forces_of",
    "uncertainty_vertices",
    "MinimalPart",
    "minimal_part",
    "OperatingPointResult",
    "SampledDataCertificate",
    "sampled_data_certificate",
    "sampled_data_certificates",
    "certificate_points",
    "certificate_constraint",
    "state_scales",
    "linearisation_gains",
]
