"""The gain reference of ``ehfls-tune gains``: every gain of every controller with its
unit, meaning, default search bounds, scale, paper value and what 0 means."""

from __future__ import annotations

from . import CONTROLLERS, get_controller

__all__ = ["gain_records", "format_gain_table"]


def gain_records(controller: str | None = None) -> list[dict]:
    """One record per gain (raw gains in engine order, then normalised forms)."""
    specs = [get_controller(controller)] if controller else list(CONTROLLERS.values())
    out = []
    for spec in specs:
        paper = spec.presets.get("paper", {})
        paper_n = spec.normalised_values(spec.resolve("paper")) if paper else {}
        for g in spec.gains + spec.normalised:
            out.append(
                {
                    "controller": spec.name,
                    "name": g.name,
                    "unit": g.unit,
                    "meaning": g.description,
                    "low": g.low,
                    "high": g.high,
                    "scale": "log" if g.log else "linear",
                    "paper": paper.get(g.name, paper_n.get(g.name, g.optional_default if paper else None)),
                    "zero": g.zero,
                    "normalises": g.normalises,
                    "optional_default": g.optional_default,
                }
            )
    return out


def format_gain_table(records: list[dict]) -> str:
    """A plain-text table, one block per controller."""
    lines: list[str] = []
    for name in dict.fromkeys(r["controller"] for r in records):
        spec = get_controller(name)
        rows = [r for r in records if r["controller"] == name]
        lines += [f"{name} — {spec.title}"]
        for o in spec.options:
            lines.append(f"  option {o.name}: {', '.join(o.choices)} (default {o.default}) — {o.description}")
        head = ("gain", "unit", "search bounds", "scale", "paper", "0 means")
        table = [head] + [
            (
                r["name"],
                r["unit"],
                f"{r['low']:g} .. {r['high']:g}",
                r["scale"],
                "—" if r["paper"] is None else f"{r['paper']:.6g}",
                r["zero"],
            )
            for r in rows
        ]
        widths = [max(len(row[i]) for row in table) for i in range(len(head) - 1)]
        for i, row in enumerate(table):
            lines.append("  " + "  ".join(c.ljust(w) for c, w in zip(row, widths)) + "  " + row[-1])
            if i:
                r = rows[i - 1]
                lines.append(
                    "      "
                    + r["meaning"]
                    + (
                        f" (optional, default {r['optional_default']:g})"
                        if r["optional_default"] is not None
                        else ""
                    )
                )
        popts = spec.preset_options.get("paper")
        if popts:
            lines.append(
                "  paper values: preset 'paper', which selects "
                + ", ".join(f"{k}: {v}" for k, v in popts.items())
                + " (units of that design differ)"
            )
        lines.append("")
    if any(r["normalises"] for r in records):
        lines.append(
            "eps<i>_n: normalised forms, accepted wherever the raw gain is (study files, --gain); "
            "gain files hold the raw value.  docs/model.md §3.3."
        )
    return "\n".join(lines).rstrip()
