"""One self-contained HTML report of a results folder (``ehfls-tune report results/<study>``).

The page has no external assets: figures are embedded as base64 PNG, styles inline, no
scripts.  Sections: study definition (the spec as YAML), overview, best trials (top 10),
best trial against the paper gains, per-scenario metrics, Pareto front (multi-objective),
convergence, time traces of the best (knee) trial, and the certificates recorded in
best.yaml.  A comparison folder (comparison.csv + one folder per controller) gets the
comparison table and one such section per controller.

Every number in a table is formatted from the trials.csv value (6 significant digits);
the exact value is kept in the cell's ``data-value`` attribute.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import math
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from .. import __version__
from ..api import ComparisonResults, StudyResults
from ..control import get_controller
from ..report.study_figures import convergence_figure, pareto_figure, trace_figure
from ..rig.export import ExportError, verify_row
from ..safe_io import TEXT_MARKERS, atomic_write_text, guard_output, own_text
from ..sim.simulate import METRIC_NAMES
from ..tuning.spec.labels import objective_title, with_unit

__all__ = ["TOP_N", "write_report"]

#: rows of the best-trials table
TOP_N = 10

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:2em auto;max-width:1100px;
color:#1b1b1b;line-height:1.4;padding:0 1em}
h1{border-bottom:2px solid #345;padding-bottom:.2em}h2{margin-top:1.8em;border-bottom:1px solid #ccd}
table{border-collapse:collapse;margin:.6em 0;font-size:.9em}
th,td{border:1px solid #ccd;padding:.25em .5em;text-align:right;white-space:nowrap}
th{background:#eef1f6;white-space:normal;vertical-align:bottom}th span.unit{font-weight:400;color:#555}
td.text,th.text{text-align:left}tr.chosen{background:#fff6d6;font-weight:600}
pre{background:#f5f6f8;border:1px solid #dde;padding:.8em;overflow:auto;font-size:.85em}
img{max-width:100%;height:auto;border:1px solid #eee;margin:.4em 0}
.ok{color:#176a2c;font-weight:600}.bad{color:#a51d1d;font-weight:600}.muted{color:#666}
ul.facts li{margin:.15em 0}div.scroll{overflow-x:auto;max-width:100%}
"""


# ---------------------------------------------------------------------- formatting
def _fmt(v) -> str:
    """A cell value as text: 6 significant digits for floats, yes/no for booleans."""
    if v is None:
        return "—"
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        if math.isnan(v):
            return "—"
        if float(v).is_integer() and abs(v) < 1e6:
            return str(int(v))
        return f"{float(v):.6g}"
    return str(v)


def _cell(v, tag: str = "td") -> str:
    if isinstance(v, (float, np.floating, int, np.integer)) and not isinstance(v, (bool, np.bool_)):
        data = "" if isinstance(v, (float, np.floating)) and math.isnan(v) else f' data-value="{float(v)!r}"'
        return f"<{tag}{data}>{html.escape(_fmt(v))}</{tag}>"
    return f'<{tag} class="text">{html.escape(_fmt(v))}</{tag}>'


def _header(h: str) -> str:
    """A column header, its unit on a line of its own (``k1_bar [1/s^2]`` → ``k1_bar``, then
    ``[1/s^2]``): columns are as wide as their numbers, so a table of every gain of a
    controller fits the page (and scrolls inside its own box when it does not)."""
    name, sep, unit = h.partition(" [")
    if not sep or not unit.endswith("]"):
        return html.escape(h)
    return f'{html.escape(name)} <br><span class="unit">[{html.escape(unit)}</span>'


def _table(
    header: list[str], rows: list[list], table_id: str | None = None, chosen: list[bool] | None = None
) -> str:
    tid = f' id="{table_id}"' if table_id else ""
    out = [
        f'<div class="scroll"><table{tid}>',
        "<thead><tr>" + "".join(f"<th>{_header(h)}</th>" for h in header) + "</tr></thead>",
        "<tbody>",
    ]
    for i, r in enumerate(rows):
        cls = ' class="chosen"' if chosen and chosen[i] else ""
        out.append(f"<tr{cls}>" + "".join(_cell(v) for v in r) + "</tr>")
    out.append("</tbody></table></div>")
    return "\n".join(out)


def _img(path: Path, alt: str) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def _value(row: pd.Series, col: str):
    v = row[col]
    return v.item() if hasattr(v, "item") else v


def _spread(front: pd.DataFrame, knee: int | None, n: int = TOP_N) -> pd.DataFrame:
    """At most ``n`` trials of a front sorted by its first objective, evenly spaced along it,
    both ends and the knee included."""
    if len(front) <= n:
        return front
    idx = set(np.round(np.linspace(0, len(front) - 1, n)).astype(int).tolist())
    pos = np.flatnonzero(front.number.to_numpy() == knee)
    if pos.size and int(pos[0]) not in idx:
        inner = sorted(idx - {0, len(front) - 1}, key=lambda i: abs(i - int(pos[0])))
        idx = (idx - {inner[0]}) | {int(pos[0])}
    return front.iloc[sorted(idx)]


# ---------------------------------------------------------------------- sections
def _evidence(r: StudyResults, gain_files: list[Path]) -> list[str]:
    """What ties this report to a gain file: toolkit version, source revision, the study's
    problem hash, best.yaml's checksum and that of every gain file given (``--gain-file``)."""
    from ..rig.gainfile import GainFileError, load_gain_file
    from ..schema import source_revision

    h = r.spec.problem_hash()
    items = [
        f"toolkit: ehfls_tune {html.escape(__version__)}, source revision "
        f"<code>{html.escape(source_revision())}</code>",
        f"study <code>{html.escape(r.name)}</code>, problem hash <code>{h}</code>",
    ]
    files = [("best.yaml", r.path / "best.yaml")] if (r.path / "best.yaml").is_file() else []
    files += [(Path(g).name if Path(g).is_absolute() else Path(g).as_posix(), Path(g)) for g in gain_files]
    for shown, path in files:
        try:
            doc = load_gain_file(path).doc
        except GainFileError as exc:
            items.append(
                f'gain file <code>{html.escape(shown)}</code>: <span class="bad">not usable '
                f"({html.escape(str(exc).split(': ', 1)[-1])})</span>"
            )
            continue
        prov = doc.provenance
        same = prov.study_hash == h
        items.append(
            f"gain file <code>{html.escape(shown)}</code>: checksum <code>{html.escape(doc.checksum)}</code>, "
            f"trial {prov.trial}, "
            + (
                '<span class="ok">exported from this study</span>'
                if same
                else f'<span class="bad">NOT from this study (problem hash {html.escape(str(prov.study_hash))})</span>'
            )
        )
    return ['<ul class="facts" id="evidence-list">'] + [f"<li>{i}</li>" for i in items] + ["</ul>"]


def _check_gain_files(gain_files) -> None:
    """A ``--gain-file`` the report is to name must be a valid gain file (schema, checksum):
    an edited or damaged file is evidence of nothing — one-line :class:`ExportError`."""
    from ..rig.gainfile import GainFileError, load_gain_file

    for g in gain_files:
        try:
            load_gain_file(g)
        except GainFileError as exc:
            raise ExportError(
                f"--gain-file {str(g)!r} is not usable ({str(exc).split(': ', 1)[-1]}); the report "
                "names only gain files that pass their checksum — re-export it, or leave it out"
            ) from None


def _study_sections(
    r: StudyResults, tmp: Path, level: int = 2, anchor: str = "", gain_files: list[Path] = ()
) -> list[str]:
    h = f"h{level}"
    names = r.objective_names
    df = r.trials
    if df.empty or not (df.state == "COMPLETE").any():
        raise ExportError(
            f"{r.path / 'trials.csv'}: no complete trial; nothing to report (run the study first)"
        )
    feas = r.feasible()
    try:
        best = r.best()
    except ExportError:
        best = None
    best_n = None if best is None else int(best["number"])
    # the chosen trial re-simulated and compared with trials.csv before anything is drawn
    best_ev = None if best is None else verify_row(r.path, r.problem(), best, traces=True)
    paper = r.paper()
    n_complete = int((df.state == "COMPLETE").sum())
    kind = "knee of the feasible Pareto front" if r.is_multi_objective else "lowest feasible objective"
    parts = [f'<{h} id="{anchor}evidence">Evidence</{h}>'] + _evidence(r, list(gain_files))
    parts += [
        f'<{h} id="{anchor}overview">Overview</{h}>',
        '<ul class="facts">',
        f"<li>controller: <b>{html.escape(r.controller)}</b>"
        + (f" {html.escape(str(r.spec.options))}" if r.spec.options else "")
        + "</li>",
        f"<li>trials: {len(df)} ({n_complete} complete, {len(feas)} feasible)</li>",
        f"<li>objectives (minimised): {html.escape('; '.join(f'{n} = {objective_title(n)}' for n in names))}; constraints: "
        f"{html.escape(', '.join(r.constraint_names))}</li>",
        f"<li>scenario instances: {html.escape(', '.join(r.scenario_labels))}; "
        f"{r.spec.duration_s:g} s, n_sub = {r.spec.n_sub}</li>",
        f"<li>optimiser: {html.escape(r.spec.optimizer.sampler)}, seed {r.spec.optimizer.seed}; "
        f"problem hash <code>{r.spec.problem_hash()}</code></li>",
        "<li>best trial ("
        + kind
        + "): "
        + ("<b>none feasible</b>" if best_n is None else f"<b>{best_n}</b>")
        + "</li>",
        "</ul>",
    ]

    spec_yaml = yaml.safe_dump(
        r.spec.model_dump(mode="json", exclude_none=True),
        sort_keys=False,
        allow_unicode=True,
        default_flow_style=None,
        width=100,
    )
    parts += [f'<{h} id="{anchor}definition">Study definition</{h}>', f"<pre>{html.escape(spec_yaml)}</pre>"]

    # best trials
    parts.append(f'<{h} id="{anchor}best-trials">Best trials</{h}>')
    if feas.empty:
        parts.append("<p><b>No feasible trial.</b></p>")
    else:
        if r.is_multi_objective:
            top = _spread(r.pareto(), best_n)
            note = (
                f"Feasible Pareto front ({len(r.pareto())} trials): {len(top)} spread along it, both ends and "
                f"the knee (highlighted) included, sorted by {names[0]}."
            )
        else:
            top = feas.sort_values(names[0]).head(TOP_N)
            note = f"The {min(TOP_N, len(feas))} feasible trials with the lowest {names[0]}."
        units = {g: get_controller(r.controller).gain(g).unit for g in r.gain_names}
        header = ["trial"] + [with_unit(n) for n in names] + [f"{g} [{units[g]}]" for g in r.gain_names]
        rows = [[int(x["number"])] + [_value(x, c) for c in names + r.gain_names] for _, x in top.iterrows()]
        parts += [
            f"<p>{html.escape(note)}</p>",
            _table(
                header,
                rows,
                table_id=f"{anchor}best-trials-table",
                chosen=[int(x["number"]) == best_n for _, x in top.iterrows()],
            ),
        ]

    if best is not None:
        parts.append(f'<{h} id="{anchor}best-vs-paper">Best trial {best_n} against the paper gains</{h}>')
        rows = []
        for i, n in enumerate(names):
            pv = None if paper is None else float(paper.F[0, i])
            rows.append([objective_title(n), _value(best, n), pv])
        parts.append(_table(["objective", f"trial {best_n}", "paper gains"], rows))
        if paper is not None and paper.G[0, 0] > 0:
            parts.append('<p class="bad">The paper gains diverge on at least one scenario of this study.</p>')
        elif paper is None:
            parts.append('<p class="muted">This controller has no paper preset.</p>')
        metrics = [m for m in (*METRIC_NAMES, "diverged") if any(c.startswith(f"{m}@") for c in df.columns)]
        labels = [lab for lab in r.scenario_labels if f"{metrics[0]}@{lab}" in df.columns] if metrics else []
        if labels:
            rows = [[lab] + [_value(best, f"{m}@{lab}") for m in metrics] for lab in labels]
            parts += [
                f"<p>Trial {best_n} per scenario instance (recorded in trials.csv):</p>",
                _table(["scenario"] + metrics, rows, table_id=f"{anchor}per-scenario-table"),
            ]

    # figures
    if r.is_multi_objective:
        p = pareto_figure(
            df, names, tmp / f"{anchor}pareto.png", paper=None if paper is None else paper.F[0], chosen=best_n
        )
        parts += [
            f'<{h} id="{anchor}pareto">Pareto front</{h}>',
            f"<p>{html.escape(names[0])} against {html.escape(names[1])}: every complete trial, "
            "feasible and infeasible, the feasible front, the knee (diamond: the chosen trial) and the "
            "paper gains (star).</p>",
            _img(p, "Pareto front"),
        ]
    p = convergence_figure(df, names[0], tmp / f"{anchor}convergence.png")
    parts += [f'<{h} id="{anchor}convergence">Convergence</{h}>', _img(p, "convergence")]
    if best is not None:
        res = best_ev.result
        p = trace_figure(res, tmp / f"{anchor}traces.png", title=f"{r.name}: trial {best_n}")
        parts += [
            f'<{h} id="{anchor}traces">Traces of trial {best_n}</{h}>',
            "<p>Re-simulated on the study's scenario instances (first four): force and reference, "
            "tracking error, applied valve voltage.</p>",
            _img(p, f"traces of trial {best_n}"),
        ]

    parts += [f'<{h} id="{anchor}certificates">Certificates</{h}>', _certificates(r)]
    return parts


def _certificates(r: StudyResults) -> str:
    doc = r.best_yaml()
    if doc is None:
        return '<p class="muted">No best.yaml in this folder.</p>'
    certs = doc.get("certificates") if isinstance(doc, dict) else None
    if not certs:
        return '<p class="muted">best.yaml records no certificates (older format; re-run the study).</p>'
    trial = (doc.get("provenance") or {}).get("trial")
    out = [f"<p>Recorded in best.yaml (trial {html.escape(str(trial))}).</p>"]
    for name, block in certs.items():
        if name == "violations":
            continue
        if isinstance(block, dict):
            rows = [[k, v] for k, v in block.items()]
            out += [f"<h4>{html.escape(name)}</h4>", _table(["quantity", "value"], rows)]
        else:
            out.append(f"<p>{html.escape(name)}: {html.escape(_fmt(block))}</p>")
    viol = certs.get("violations") or []
    if viol:
        out.append(
            '<p class="bad">Violations:</p><ul>'
            + "".join(f"<li>{html.escape(str(v))}</li>" for v in viol)
            + "</ul>"
        )
    else:
        out.append('<p class="ok">No violations.</p>')
    return "\n".join(out)


def _comparison_sections(c: ComparisonResults) -> list[str]:
    t = c.tables_2_3()
    header = [
        "controller",
        "gains",
        "scenario",
        "peak [N]",
        "RMSE [N]",
        "paper peak [N]",
        "paper RMSE [N]",
        "chattering [V²]",
        "saturated",
        "diverged",
    ]
    rows = [
        [
            x.controller,
            x.gains,
            x.scenario,
            x.peak_error_N,
            x.rmse_N,
            x.paper_peak_N,
            x.paper_rmse_N,
            x.chattering_energy_V2,
            x.saturation_fraction,
            bool(x.diverged),
        ]
        for x in t.itertuples()
    ]
    return [
        '<h2 id="comparison">Controllers compared (Tables 2–3 analogue)</h2>',
        "<p>Best tuned trial and paper gains of each controller on the same scenarios (comparison.csv). "
        "Paper columns: the experimental Tables 2–3 of the paper (rig, not this model). Metrics of diverged "
        "runs are accumulated up to the divergence.</p>",
        _table(header, rows, table_id="comparison-table"),
    ]


def _page(title: str, body: list[str]) -> str:
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    return "\n".join(
        [
            "<!DOCTYPE html>",
            '<html lang="en"><head><meta charset="utf-8">',
            f'{TEXT_MARKERS["report"][0]} {html.escape(__version__)}">',
            '<meta name="viewport" content="width=device-width, initial-scale=1">',
            f"<title>{html.escape(title)}</title>",
            f"<style>{_CSS}</style></head><body>",
            *body,
            f'<hr><p class="muted">ehfls_tune {html.escape(__version__)}, generated {now}.</p>',
            "</body></html>",
            "",
        ]
    )


def write_report(
    results_dir: str | Path, out: str | Path | None = None, gain_files=(), force: bool = False
) -> Path:
    """Write one self-contained HTML report of ``results_dir``; returns its path
    (default ``results_dir/report.html``).  ``gain_files``: YAML gain files exported from
    the study, whose checksums the report records (and checks against the study).
    ``out`` follows the output rule (:func:`~ehfls_tune.safe_io.guard_output`): never a
    file of the folder, a gain file or a foreign file; an earlier report only with ``force``."""
    d = Path(results_dir)
    out = Path(out) if out is not None else d / "report.html"
    guard_output(  # before the figures are drawn
        out,
        "-o",
        own=own_text("report"),
        what="report",
        force=force,
        inputs=[("a --gain-file", g) for g in gain_files],
        extensions=("html",),
    )
    _check_gain_files(gain_files)
    with tempfile.TemporaryDirectory(prefix="ehfls_report_") as tmpdir:
        tmp = Path(tmpdir)
        if not (d / "study.json").is_file() and (d / "comparison.csv").is_file():
            c = ComparisonResults(d)
            title = f"Comparison {d.name}"
            body = [f"<h1>{html.escape(title)}</h1>"] + _comparison_sections(c)
            for name, r in c.studies.items():
                body += [f'<h2 id="{name}">{html.escape(name)} ({html.escape(r.name)})</h2>']
                body += _study_sections(r, tmp, level=3, anchor=f"{name}-")
        else:
            r = StudyResults(d)
            title = f"Study {r.name}"
            body = [f"<h1>{html.escape(title)}</h1>"]
            if r.spec.description:
                body.append(f"<p>{html.escape(r.spec.description)}</p>")
            body += _study_sections(r, tmp, gain_files=list(gain_files))
        text = _page(title, body)
    return atomic_write_text(out, text, "report")
