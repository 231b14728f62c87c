"""The C interface of the generated rig controller: struct fields, units, initial memory.

One description serves the code generator (:mod:`.generate`), the gain-file C header
(:func:`ehfls_tune.rig.gainfile.write_c_header` initialises the same gain and model
structs) and the tests (ctypes mirrors of the structs).  The field lists enter the law
hash (:mod:`.source`), so a header and a gain file built for different layouts cannot be
compiled together (the headers cross-check the hash with ``#error``).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..control import get_controller
from ..model.parameters import DPR, KF, N_PARAMS, PS, QR, TH1, TH2, TH3, TH4, TH5, TH6, UMAX, PlantParameters

__all__ = [
    "Field",
    "MODEL",
    "MODEL_FIELDS",
    "INPUT_FIELDS",
    "OUTPUT_FIELDS",
    "memory_layout",
    "ascii_text",
    "gain_fields",
    "memory_fields",
    "initial_memory",
    "model_values",
    "model_values_from_document",
    "type_name",
    "struct_typedef",
    "interface_description",
]


@dataclass(frozen=True)
class Field:
    """One ``double`` member of a generated struct."""

    name: str
    unit: str
    description: str = ""


#: the nominal model the law reads: (field, unit, engine parameter index, gain-file group)
#: — the θ's, k_f and the valve, under their gain-file keys; plus the sample rate.
MODEL = (
    (Field("sensor_stiffness", "N/m", "k_f"), KF, "nominal_model"),
    (Field("theta1", "m^2/kg", "A_p/m_p"), TH1, "nominal_model"),
    (Field("theta2", "1/s", "B_p/m_p"), TH2, "nominal_model"),
    (Field("theta3", "1/kg", "1/m_p"), TH3, "nominal_model"),
    (Field("theta4", "N/(m^3)", "4 beta_e A_p/V_t"), TH4, "nominal_model"),
    (Field("theta5", "1/s", "4 beta_e C_ip/V_t"), TH5, "nominal_model"),
    (Field("theta6", "Pa/m^3", "4 beta_e/V_t"), TH6, "nominal_model"),
    (Field("u_max", "V", "valve input saturation"), UMAX, "valve"),
    (Field("rated_flow", "m^3/s", "valve rated flow Q_r"), QR, "valve"),
    (Field("rated_pressure_drop", "Pa", "pressure drop of the rating"), DPR, "valve"),
    (Field("supply_pressure", "Pa", "P_s"), PS, "valve"),
    (Field("sample_rate_hz", "Hz", "controller rate 1/T_s"), None, None),
)
MODEL_FIELDS = tuple(f for f, _, _ in MODEL)

#: this sample's measurements and reference (same for every controller)
INPUT_FIELDS = (
    Field("force", "N", "measured force F"),
    Field("velocity", "m/s", "measured piston velocity"),
    Field("pressure", "Pa", "measured load pressure P_L"),
    Field("dist_velocity", "m/s", "measured disturbance-cylinder velocity"),
    Field("dist_accel", "m/s^2", "measured disturbance-cylinder acceleration"),
    Field("ref", "N", "reference force F_r(t_k)"),
    Field("ref_d1", "N/s", "first derivative of F_r"),
    Field("ref_d2", "N/s^2", "second derivative of F_r"),
    Field("ref_d3", "N/s^3", "third derivative of F_r"),
)

OUTPUT_FIELDS = (
    Field("valve_command", "V", "u_cmd before saturation (|u_cmd| >= u_max: saturated)"),
    Field("valve", "V", "clip(u_cmd, -u_max, u_max): write this to the valve (0 on a fault)"),
)


def memory_layout(controller: str) -> tuple[tuple[Field, str | float], ...]:
    """Controller memory (the engine's memory rows, in order) and its initial value: a
    model field name (a nominal parameter) or a number — as the simulator starts a run.

    Read off the controller's ``initial_memory`` function evaluated on symbols named after
    the model fields (a C init can only copy a model field or write a constant).
    """
    import casadi

    spec = get_controller(controller)
    names = {index: f.name for f, index, _ in MODEL if index is not None}
    nom = [casadi.SX.sym(names.get(i, f"unused{i}")) for i in range(N_PARAMS)]
    values = _py(spec.initial_memory)(nom)
    out = []
    for m, v in zip(spec.memory, values):
        field = Field(m.c_name, ascii_text(m.unit), ascii_text(m.description))
        if isinstance(v, (int, float)):
            out.append((field, float(v)))
        elif isinstance(v, casadi.SX) and v.is_symbolic() and v.name() in names.values():
            out.append((field, v.name()))
        elif isinstance(v, casadi.SX) and v.is_constant():
            out.append((field, float(v)))
        else:
            raise ValueError(
                f"controller {spec.name}: initial memory {m.name} = {v} is neither a "
                "nominal model field nor a constant; the C init cannot express it"
            )
    return tuple(out)


def _py(func):
    return getattr(func, "py_func", func)


#: the generated files are ASCII: the gain meanings' symbols spelled out
_ASCII = {
    "²": "^2",
    "³": "^3",
    "⁴": "^4",
    "⁵": "^5",
    "⁶": "^6",
    "−": "-",
    "·": "*",
    "Σ": "sum ",
    "θ": "theta",
    "̂": "_hat",
    "β": "beta",
    "δ": "delta",
    "ε": "eps",
    "κ": "kappa",
    "σ": "sigma",
    "Υ": "Upsilon",
    "γ": "gamma",
    "ż": "dz",
    "ẋ": "dx",
    "≥": ">=",
    "≤": "<=",
    "→": "->",
    "×": "x",
    "…": "...",
    "ē": "e_bar",
    "̄": "_bar",
    "φ": "phi",
    "ė": "de",
    "–": "-",
    "—": "-",
    "’": "'",
    "“": '"',
    "”": '"',
    "≈": "~",
    "°": " deg",
    "µ": "u",
}


def ascii_text(text: str) -> str:
    """``text`` with the symbols above spelled out and anything else non-ASCII as ``?``."""
    out = "".join(_ASCII.get(ch, ch) for ch in text)
    return out.encode("ascii", "replace").decode("ascii")


def gain_fields(controller: str) -> tuple[Field, ...]:
    """The gain struct: every gain of the controller, in the gain file's order."""
    spec = get_controller(controller)
    return tuple(Field(g.name, ascii_text(g.unit), ascii_text(g.description)) for g in spec.gains)


def memory_fields(controller: str) -> tuple[Field, ...]:
    return tuple(f for f, _ in memory_layout(controller))


def initial_memory(controller: str, model: dict[str, float]) -> tuple[float, ...]:
    """The memory a run starts with, from model struct values (``model_values``)."""
    return tuple(model[v] if isinstance(v, str) else float(v) for _, v in memory_layout(controller))


def model_values(nominal: PlantParameters) -> dict[str, float]:
    """Model struct values of a nominal plant (exactly the engine's parameter vector)."""
    vec = nominal.vector()
    out = {f.name: float(vec[i]) for f, i, _ in MODEL if i is not None}
    out["sample_rate_hz"] = 1.0 / nominal.sample_period_s
    return out


def model_values_from_document(doc: dict) -> dict[str, float]:
    """Model struct values of a gain-file document (its nominal_model, valve, sample rate)."""
    out = {f.name: float(doc[group][f.name]["value"]) for f, _, group in MODEL if group is not None}
    out["sample_rate_hz"] = float(doc["sample_rate_hz"])
    return out


def type_name(controller: str, struct: str) -> str:
    return f"ehfls_{controller}_{struct}_t"


def struct_typedef(controller: str, struct: str, fields: tuple[Field, ...], guard: bool) -> list[str]:
    """C lines of ``typedef struct {...} ehfls_<controller>_<struct>_t;``.

    With ``guard`` the typedef sits in ``#ifndef EHFLS_<C>_<S>_T_DEFINED`` so that the
    generated header and the gain-file header (both written from this function) can be
    included together.
    """
    name = type_name(controller, struct)
    width = max(len(f.name) for f in fields) + 1
    body = ["typedef struct {"]
    for f in fields:
        doc = f"{f.description} " if f.description else ""
        body.append(f"    double {(f.name + ';').ljust(width)}  /* {doc}[{f.unit}] */")
    body.append(f"}} {name};")
    if not guard:
        return body
    macro = f"{name.upper()}_DEFINED"
    return [f"#ifndef {macro}", f"#define {macro}"] + body + [f"#endif /* {macro} */"]


def interface_description(controller: str) -> str:
    """Text of the whole C interface of one controller (enters the law hash)."""
    lines = []
    for struct, fields in (
        ("gains", gain_fields(controller)),
        ("model", MODEL_FIELDS),
        ("memory", memory_fields(controller)),
        ("input", INPUT_FIELDS),
        ("output", OUTPUT_FIELDS),
    ):
        lines.append(struct + ": " + ", ".join(f"{f.name}[{f.unit}]" for f in fields))
    lines.append("initial memory: " + ", ".join(repr(v) for _, v in memory_layout(controller)))
    return "\n".join(lines)
