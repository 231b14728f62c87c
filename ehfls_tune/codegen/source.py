"""The law of a controller as it executes, and its hash (stamped into generated code and gain files).

The hash covers exactly what the rig controller executes: the floating-point algorithm of
one sample — the controller's law, the valve inversion of eq. 67 for flow laws and the
saturation, traced through CasADi SX with the exact primitives (:func:`.law.step_function`)
for every combination of the controller's options — plus the engine gain-vector layout
(gain names, option codes, numeric options) and the C interface
(:func:`.interface.interface_description`).  A change of the arithmetic, the layout or the
interface changes the hash; reformatting, renaming or moving the Python source does not,
nor does an edit elsewhere (the plant's RK4, the scenarios, the tuners).
"""

from __future__ import annotations

import hashlib
import itertools
from collections.abc import Mapping

from ..control import get_controller
from .interface import interface_description
from .law import emit_algorithm, step_function

__all__ = ["law_algorithm", "law_source", "law_hash", "law_hash32"]


def law_algorithm(controller: str, options: Mapping[str, str] | None = None) -> str:
    """The sample's algorithm as C statements on neutral names: one line per SX
    instruction (inputs ``in<i>[<k>]``, results ``out<i>[<k>]``, constants as exact reprs)."""
    f = step_function(controller, options)
    inputs = [[f"in{i}[{k}]" for k in range(f.nnz_in(i))] for i in range(f.n_in())]
    outputs = [[f"out{i}[{k}]" for k in range(f.nnz_out(i))] for i in range(f.n_out())]
    return "\n".join(emit_algorithm(f, inputs, outputs))


def law_source(controller: str) -> str:
    """The text the law hash is taken over (algorithm per option set, gain layout, C interface)."""
    spec = get_controller(controller)
    parts = [f"ehfls_tune law, controller {spec.name}"]
    for combo in itertools.product(*(sorted(o.choices) for o in spec.options)):
        opts = dict(zip((o.name for o in spec.options), combo, strict=True))
        parts.append("options: " + (", ".join(f"{k}={v}" for k, v in opts.items()) or "(none)"))
        parts.append(law_algorithm(spec.name, opts))
    parts.append("gains: " + ", ".join(spec.gain_names))
    parts.append("options: " + "; ".join(f"{o.name}={dict(o.choices)!r}" for o in spec.options))
    parts.append(f"numeric options: {dict(spec.numeric_options)!r}")
    parts.append(interface_description(spec.name))
    return "\n".join(parts)


_HASHES: dict[int, tuple[object, str]] = {}  # id(controller) → (controller, hash)


def law_hash(controller: str) -> str:
    """``sha256:<hex>`` of :func:`law_source` (computed once per registered controller object)."""
    spec = get_controller(controller)
    known = _HASHES.get(id(spec))
    if known is None or known[0] is not spec:
        known = (spec, "sha256:" + hashlib.sha256(law_source(spec.name).encode()).hexdigest())
        _HASHES[id(spec)] = known
    return known[1]


def law_hash32(full_hash: str) -> int:
    """The first 32 bits of a law hash (the ``#error`` cross-check between C headers)."""
    return int(full_hash.split(":", 1)[1][:8], 16)
