"""Export a trial of a results folder to a rig gain file, and check a gain file."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import BadInput
from ..model.parameters import PAPER_PARAMETERS
from ..model.scenarios import ScenarioError, build_instances
from ..sim.simulate import simulate
from ..tuning.problem.tuning_problem import TuningProblem, per_scenario_values, score_diverged
from ..tuning.results.evidence import REPRODUCE_RTOL, EvidenceError, check_folder, has_storage, verify_trial
from ..tuning.results.trials import best_trial_number
from ..tuning.spec.scenario import ScenarioSpec
from ..tuning.spec.study_file import StudySpec
from .gainfile import (
    DEFAULT_DURATION_S,
    DEFAULT_N_SUB,
    WRITERS,
    GainFileError,
    LoadedGains,
    build_document,
    load_gain_file,
)

__all__ = [
    "ExportError",
    "MARGIN_RECORD",
    "certificates_for",
    "load_results",
    "verify_row",
    "study_problem",
    "pick_trial",
    "trial_document",
    "trial_time_utc",
    "relative_path",
    "export_trial_file",
    "export",
    "EXPORT_MARKERS",
    "is_previous_export",
    "FORMAT_EXTENSIONS",
    "check_format",
    "export_format",
    "check_export_target",
    "recorded_requirements",
    "check_file",
    "check_recorded_plant",
    "recorded_scenarios",
]

try:  # the rig code's timing (docs/rig-code.md; model/scenarios.py after issue 20)
    from ..model.scenarios import RIG_DELAY_SAMPLES
except ImportError:  # pragma: no cover - until the timing branch is merged
    RIG_DELAY_SAMPLES = 1


class ExportError(BadInput):
    """An export that is refused (one line)."""


#: the margin figures a gain file records under ``certificates.sampled_data``
MARGIN_RECORD = (
    "delay_samples",
    "gain_margin_dB",
    "gain_margin_low_dB",
    "phase_margin_deg",
    "delay_margin_samples",
    "crossover_Hz",
    "margins_valid",
)


def certificates_for(
    controller: str,
    gains: dict,
    options: dict,
    nominal=PAPER_PARAMETERS,
    *,
    delay_samples: int = 0,
    requirements: dict | None = None,
    require_q: bool = True,
) -> tuple[dict, list[str]]:
    """Certificates (Q-margin LMI, sampled-data with ``delay_samples`` of computation delay,
    stability margins) and the list of what they fail; ``requirements`` (margin requirements,
    keys of :data:`~ehfls_tune.stability.margins.DEFAULT_REQUIREMENTS`) are recorded and
    judged (None: neither); ``require_q``: Q ≻ 0 is a requirement (a study that names the
    ``q_margin`` constraint; recorded as ``q_margin_lmi.required``), else only recorded."""
    from ..control import get_controller
    from ..stability.check import check_gains
    from ..stability.margins import margin_problems

    rep = check_gains(controller, gains, options, nominal, delay_samples=delay_samples)
    certs: dict = {
        "sampled_data": {
            k: rep.get(k)
            for k in (
                "sampled_data_certified",
                "spectral_radius_max",
                "worst_vertex",
                "neutral_modes",
                "lmi_status",
            )
            + MARGIN_RECORD
        }
    }
    if requirements is not None:
        certs["sampled_data"]["requirements"] = dict(requirements)
    problems = []
    if get_controller(controller).has_q_margin:
        certs["q_margin_lmi"] = {
            "margin": rep.get("q_margin_lmi"),
            "margin_eig": rep.get("q_margin"),
            "positive_definite": rep.get("q_positive_definite"),
            "solver": rep.get("q_solver", "CLARABEL"),
            "status": rep.get("q_status"),
            "required": bool(require_q),
        }
        if require_q and not rep.get("q_positive_definite"):
            problems.append(f"Q not positive definite (margin {rep.get('q_margin_lmi')})")
    if not rep.get("sampled_data_certified"):
        problems.append(
            f"sampled-data loop not certified (spectral radius {rep.get('spectral_radius_max')}, "
            f"worst {rep.get('worst_vertex')})"
        )
    if requirements is not None:
        problems += [f"margin below requirement: {p}" for p in margin_problems(rep, requirements)]
    return json.loads(json.dumps(certs, default=_plain)), problems


def _plain(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, np.bool_):
        return bool(v)
    return str(v)


def load_results(results_dir: str | Path) -> tuple[StudySpec, Path, pd.DataFrame]:
    """study.json and trials.csv of a results folder; a damaged file, a trials.csv that its
    folder's other files (summary.md, best.yaml, pareto.csv, study.db) contradict, or a plant
    or signal file changed since the study ran → one-line ExportError
    (:func:`ehfls_tune.tuning.results.evidence.check_folder`)."""
    from ..tuning.results.folder import load_folder

    d = Path(results_dir)
    if not (d / "study.json").is_file() or not (d / "trials.csv").is_file():
        raise ExportError(
            f"{d}: not a results folder of a single-controller study "
            "(needs study.json and trials.csv; run the study first)"
        )
    try:
        spec, base, df = load_folder(d)  # pandas >= 2 parses floats round-trip exactly
        if (d / "best.yaml").is_file():
            load_gain_file(d / "best.yaml")  # its checksum: an edited best.yaml vouches for nothing
        check_folder(d, spec, base, df)
    except ValueError as exc:
        raise ExportError(str(exc)) from None
    return spec, base, df


def verify_row(results_dir: str | Path, problem: TuningProblem, row: pd.Series, traces: bool = False):
    """The chosen trial re-derived: compared with the storage already when the folder holds it
    (:func:`load_results`), else re-simulated on the study's scenarios; returns the
    re-simulation (None when the storage vouched for it and no traces were asked)."""
    if has_storage(Path(results_dir)) and not traces:
        return None
    try:
        return verify_trial(Path(results_dir), problem, row, traces=traces)
    except EvidenceError as exc:
        raise ExportError(str(exc)) from None


def study_problem(spec: StudySpec, base: Path, results_dir: str | Path) -> TuningProblem:
    """The study's problem for a results folder; a plant or signal file that moved, vanished or
    no longer loads → one-line :class:`ExportError` naming the folder and the file."""
    try:
        return TuningProblem(spec, base)
    except ValueError as exc:  # PlantFileError, ScenarioError, InputError: one line each
        raise ExportError(f"{results_dir}: the study's files no longer load: {exc}") from None


def pick_trial(df: pd.DataFrame, spec: StudySpec, trial: int | None, knee: bool) -> pd.Series:
    names = [o.label for o in spec.objectives]
    if trial is not None:
        rows = df[df.number == trial]
        if rows.empty:
            raise ExportError(f"trial {trial} not found; allowed: 0..{int(df.number.max())}")
        return rows.iloc[0]
    if knee and len(names) < 2:
        raise ExportError("--knee needs a multi-objective study; use --best")
    best = best_trial_number(df, names)  # the knee already, for several objectives
    if best is None:
        raise ExportError("no feasible trial to export (use --trial N --force to export an infeasible one)")
    return df[df.number == best].iloc[0]


def trial_document(
    problem: TuningProblem, study_name: str, row: pd.Series, force: bool, out_dir: str | Path = "."
) -> dict:
    """Gain-file document for a trials.csv row; refuses violations unless ``force``.  The
    files it names (plant, reference and disturbance files) are written relative to
    ``out_dir``, the folder the gain file goes to (never as absolute paths: the file reads
    the same on another machine or checkout; ``check`` resolves them against its folder)."""
    spec = problem.spec
    gains = problem.gains_of({n: float(row[n]) for n in problem.names})
    violations = [
        f"constraint {c} violated (g = {row[f'g_{c}']:.4g})"
        for c in problem.constraint_names
        if f"g_{c}" in row and not row[f"g_{c}"] <= 0
    ]
    from ..tuning.problem.constraints import study_delay_samples, study_requirements

    certs, problems = certificates_for(
        problem.controller.name,
        gains,
        problem.options,
        problem.nominal,
        delay_samples=study_delay_samples(spec),
        require_q="q_margin" in problem.constraint_names,
    )
    certs["sampled_data"]["requirements"] = study_requirements(problem.constraints)  # judged by check
    violations += problems
    if violations and not force:
        raise ExportError(
            f"trial {int(row['number'])} of {study_name}: "
            + "; ".join(violations)
            + " — refused (use --force to export with the violations written into the file)"
        )
    certs["violations"] = violations
    per_scenario = {k: float(v) for k, v in row.items() if "@" in str(k) and _finite(v)}
    plant = spec.plant_model(problem.base_dir)
    provenance = {
        "study": study_name,
        "study_hash": spec.problem_hash(),
        "trial": int(row["number"]),
        "origin": str(row.get("origin", "")) or None,
        "optimizer": spec.optimizer.sampler,
        "seed": spec.optimizer.seed,
        "objectives": {n: float(row[n]) for n in problem.objective_names},
        "per_scenario": per_scenario,
        "scenarios": [_scenario_record(s, problem.base_dir, out_dir, plant) for s in spec.scenarios],
        "duration_s": spec.duration_s,
        "n_sub": spec.n_sub,
        "nominal_model_origin": (
            {**plant.origin(), "plant_file": relative_path(plant.path, out_dir)}
            if plant is not None
            else {"source": "docs/model.md §1 (paper Table 1)"}
        ),
    }
    return build_document(
        problem.controller.name,
        gains,
        problem.options,
        problem.nominal,
        provenance,
        certs,
        delay_samples=study_delay_samples(spec),
        created_utc=trial_time_utc(row),
    )


def trial_time_utc(row: pd.Series) -> str | None:
    """The trial's completion time as ``YYYY-MM-DDTHH:MM:SSZ`` (trials.csv ``datetime_complete``,
    which Optuna records in local time), None when the row has none."""
    value = row.get("datetime_complete")
    if (
        value is None
        or (isinstance(value, float) and value != value)
        or str(value).strip() in ("", "nan", "NaT")
    ):
        return None
    import datetime as dt

    try:  # a naive stamp is local time (astimezone assumes so)
        t = dt.datetime.fromisoformat(str(value)).astimezone(dt.UTC)
    except ValueError:
        return None
    return t.strftime("%Y-%m-%dT%H:%M:%SZ")


def _finite(v) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def relative_path(path: str | Path, out_dir: str | Path) -> str:
    """``path`` relative to the folder ``out_dir`` (POSIX separators), as a written file names it."""
    return Path(os.path.relpath(Path(path).resolve(), Path(out_dir).resolve())).as_posix()


def _scenario_record(s: ScenarioSpec, base: Path, out_dir: str | Path, plant=None) -> dict:
    d = s.model_dump(mode="json", exclude_none=True)
    unc = d.get("uncertainty")
    if unc is not None:  # from_plant: the plant file's ranges, written out
        if unc.pop("from_plant", False) and plant is not None:
            unc["ranges"] = {k: [a, b] for k, a, b in plant.uncertainty_ranges()}
    for key in ("reference_file", "disturbance_file"):
        if key in d:
            d[key] = relative_path(base / d[key], out_dir)
    return d


def export_trial_file(
    path: Path, problem: TuningProblem, study_name: str, trial: int, gains: dict, row: pd.Series
) -> None:
    """best.yaml of a results folder: the rig format, violations (if any) written in."""
    from ..safe_io import atomic_write_with

    doc = trial_document(problem, study_name, row, force=True, out_dir=Path(path).parent)
    atomic_write_with(path, lambda tmp: WRITERS["yaml"](doc, tmp), "best.yaml")


def export(
    results_dir: str | Path,
    out: str | Path,
    *,
    trial: int | None = None,
    knee: bool = False,
    fmt: str | None = None,
    force: bool = False,
) -> dict:
    """Export one trial of ``results_dir`` to ``out`` in ``fmt`` (None: the format of
    ``out``'s extension, :data:`FORMAT_EXTENSIONS`); returns the document."""
    check_format(fmt)
    spec, base, df = load_results(results_dir)
    fmt = check_export_target(out, fmt)
    problem = study_problem(spec, base, results_dir)
    row = pick_trial(df, spec, trial, knee)
    verify_row(results_dir, problem, row)  # an edited trials.csv is refused, not exported
    doc = trial_document(problem, Path(results_dir).name, row, force, out_dir=Path(out).parent)
    WRITERS[fmt](doc, out)
    return doc


#: first-line markers of the files ``export`` writes (YAML, MATLAB, C header)
EXPORT_MARKERS = (
    "ehfls_tune rig gain file",
    "ehfls_tune gain file",
    "generated from the ehfls_tune YAML gain file",
)


def is_previous_export(path: Path) -> bool:
    """Whether ``path`` starts like a file written by ``export`` (its first line's marker)."""
    from ..safe_io import has_text_marker

    return has_text_marker(path, EXPORT_MARKERS, lines=1)


#: the extensions of each export format: the extension decides the format (``--format``
#: omitted) or must be the given format's — a gain file named ``g.yaml`` is always YAML
FORMAT_EXTENSIONS = {"yaml": ("yaml", "yml"), "matlab": ("m",), "c-header": ("h",)}


def check_format(fmt: str | None) -> None:
    """``--format`` is one of :data:`FORMAT_EXTENSIONS` (or None: the extension decides)."""
    if fmt is not None and (not isinstance(fmt, str) or fmt not in FORMAT_EXTENSIONS):
        raise ExportError(f"--format {fmt!r}; allowed: {', '.join(FORMAT_EXTENSIONS)}")


def export_format(out: str | Path, fmt: str | None = None) -> str:
    """The format an export to ``out`` is written in: ``fmt``, or the one of ``out``'s
    extension (a device such as ``/dev/null``: ``fmt`` or yaml); the extension itself is
    checked by :func:`check_export_target`."""
    if fmt is not None:
        return fmt
    ext = Path(out).suffix.lstrip(".").lower()
    return next((f for f, exts in FORMAT_EXTENSIONS.items() if ext in exts), "yaml")


def check_export_target(out: str | Path, fmt: str | None = None, inputs=()) -> str:
    """Export writes only new files or its own previous exports — never a study's own files
    (trials.csv, best.yaml, … of a results folder) nor any other existing file, even with --force
    (the toolkit's one output rule, :func:`~ehfls_tune.safe_io.guard_output`; a previous
    export is replaced without --force, whose meaning here is "despite violations") — and
    only under an extension of its format (:data:`FORMAT_EXTENSIONS`: ``.yaml``/``.yml``,
    ``.m``, ``.h``; with ``fmt`` None the extension decides); never one of ``inputs``
    (``(label, path)`` pairs, as :func:`~ehfls_tune.safe_io.guard_output`).  Returns the format."""
    from ..safe_io import OutputError, guard_output

    check_format(fmt)
    if fmt is None:
        allowed = tuple(e for exts in FORMAT_EXTENSIONS.values() for e in exts)
        note = "the extension decides the format: " + ", ".join(
            f"{'/'.join('.' + e for e in exts)} {f}" for f, exts in FORMAT_EXTENSIONS.items()
        )
    else:
        allowed = FORMAT_EXTENSIONS[fmt]
        note = f"--format {fmt} writes {'/'.join('.' + e for e in allowed)} files; without --format the extension decides"
    try:
        guard_output(
            out,
            "-o",
            own=is_previous_export,
            what="gain file",
            writer="export",
            force=True,
            extensions=allowed,
            note=note,
            inputs=inputs,
        )
    except OutputError as exc:
        raise ExportError(str(exc)) from None
    return export_format(out, fmt)


def recorded_requirements(g: LoadedGains) -> dict:
    """The margin requirements a gain file records (export), else the defaults."""
    from ..stability.margins import DEFAULT_REQUIREMENTS

    rec = (g.doc.certificates.sampled_data or {}).get("requirements")
    return dict(rec) if isinstance(rec, dict) else dict(DEFAULT_REQUIREMENTS)


def check_file(
    path: str | Path, code_dir: str | Path | None = None, delay_samples: int | None = None
) -> dict:
    """Validate a gain file, re-simulate its recorded scenarios, re-run its certificates.

    The certificates and margins are computed for the file's timing, or ``delay_samples``
    when given (report keys ``timing``, ``recorded_timing``, ``timing_warning``), and judged
    against the file's recorded margin requirements or the defaults (``requirements``,
    ``margin_problems``).

    Returns a JSON-able report; ``ok`` is True when the file is valid, every recorded
    per-scenario value reproduces within ``REPRODUCE_RTOL`` and the certificates hold
    (and, with ``code_dir``, the generated code there has the file's law hash and options:
    report key ``code``).  Invalid files raise :class:`GainFileError`, unreadable code
    :class:`~ehfls_tune.codegen.verify.CodeStampError`.
    """
    g = load_gain_file(path)
    check_recorded_plant(g)
    code = None
    if code_dir is not None:
        from ..codegen.verify import compare_code

        code = compare_code(g.controller, g.options, g.doc.provenance.law_hash, code_dir)
    prov = g.doc.provenance
    report: dict = {
        "file": str(path),
        "controller": g.controller,
        "schema_ok": True,
        "checksum_ok": True,
        "provenance_checksummed": g.doc.schema_version >= 2,
        "gains": g.gains,
    }
    drift = []
    if prov.scenarios:
        instances, n_sub = _recorded_instances(g)
        res = simulate(g.controller, g.gains, instances, options=g.options, nominal=g.nominal, n_sub=n_sub)
        worst = TuningProblem.worst_case_bounds(res.instances, g.nominal)
        now = per_scenario_values(res, score_diverged(res, worst), 0)
        for key, recorded in prov.per_scenario.items():
            if key not in now:
                drift.append(
                    {
                        "scenario": key.split("@", 1)[-1],
                        "metric": key.split("@")[0],
                        "recorded": recorded,
                        "now": None,
                        "reason": "scenario not reproduced",
                    }
                )
                continue
            if not math.isclose(now[key], recorded, rel_tol=REPRODUCE_RTOL, abs_tol=1e-12):
                drift.append(
                    {
                        "scenario": key.split("@", 1)[1],
                        "metric": key.split("@")[0],
                        "recorded": recorded,
                        "now": now[key],
                        "rel_diff": abs(now[key] - recorded) / max(abs(recorded), 1e-300),
                    }
                )
        report["simulated"] = now
    report["reproduces"] = not drift
    report["drift"] = drift
    from ..stability.delay import check_delay, timing_dict

    recorded = g.delay_samples  # the file's timing (a file without one: the ideal loop, 0)
    k = recorded if delay_samples is None else check_delay(delay_samples)
    req = recorded_requirements(g)
    q_record = g.doc.certificates.q_margin_lmi or {}
    certs, problems = certificates_for(
        g.controller,
        g.gains,
        g.options,
        g.nominal,
        delay_samples=k,
        requirements=req,
        require_q=q_record.get("required", True) is not False,  # files before it: required
    )
    sd = certs.get("sampled_data") or {}
    report["timing"] = timing_dict(k)
    report["recorded_timing"] = timing_dict(recorded)
    report["timing_warning"] = (
        f"certified for {recorded} sample(s) of computation delay; the rig code runs with "
        f"{RIG_DELAY_SAMPLES} (docs/rig-code.md)"
        if recorded != RIG_DELAY_SAMPLES
        else None
    )
    for key in ("gain_margin_dB", "gain_margin_low_dB", "phase_margin_deg", "delay_margin_samples"):
        report[key] = sd.get(key)
    report["spectral_radius_max"] = sd.get("spectral_radius_max")
    report["crossover_Hz"] = sd.get("crossover_Hz")
    report["margins_valid"] = sd.get("margins_valid")
    report["requirements"] = req
    report["margin_problems"] = [p for p in problems if p.startswith("margin below requirement")]
    report["certificates"] = certs
    report["certificate_problems"] = problems
    report["recorded_violations"] = list(g.doc.certificates.violations)
    report["ok"] = not drift and not problems
    if code is not None:
        report["code"] = code
        report["ok"] = report["ok"] and code["matches"]
    return report


def check_recorded_plant(g: LoadedGains) -> None:
    """The plant file a gain file's nominal model came from (``provenance.nominal_model_origin``)
    is still where it was and holds what it held at the export (sha256, as ``run`` checks a
    study's files); a changed or moved one → one-line GainFileError."""
    origin = g.doc.provenance.nominal_model_origin or {}
    pf, sha = origin.get("plant_file"), origin.get("plant_sha256")
    if not isinstance(pf, str) or not isinstance(sha, str):
        return
    from ..calibration.plantfile import PlantFileError, load_plant_file

    p = Path(pf) if Path(pf).is_absolute() else g.path.parent / pf
    key = "provenance.nominal_model_origin.plant_file"
    if not p.is_file():
        raise GainFileError(
            f"{g.path}: {key} {pf!r} is missing (moved or deleted since the export); put it back "
            "at that path — the gains were tuned on it"
        )
    try:
        now = load_plant_file(p).sha256
    except PlantFileError as exc:
        raise GainFileError(f"{g.path}: {key} no longer loads: {exc}") from None
    if now != sha:
        raise GainFileError(
            f"{g.path}: {key} {pf!r} changed since the export (sha256 {now[:16]}…, recorded "
            f"{sha[:16]}…); the gains were tuned on the old contents — restore it or re-run the study"
        )


def _recorded_instances(g: LoadedGains):
    """The provenance scenarios as engine instances (relative files from the gain file's
    folder) and n_sub, after checking the re-simulation fits the budget; refusals →
    one-line GainFileError before anything is simulated."""
    prov = g.doc.provenance
    try:
        _, _, n_sub = prov.check_run_size(g.doc.sample_rate_hz)
    except ValueError as exc:
        raise GainFileError(f"{g.path}: {exc}") from None
    out = [s.build(prov.duration_s or DEFAULT_DURATION_S, g.path.parent) for s in prov.scenarios]
    try:
        return build_instances(out, g.nominal), n_sub  # reads and checks the recorded signal files
    except ScenarioError as exc:
        raise GainFileError(f"{g.path}: provenance.scenarios: {exc}") from None


def recorded_scenarios(files: list[LoadedGains]) -> tuple[list, float | None, int | None]:
    """The union of the scenarios the gain ``files`` record (``provenance.scenarios``; a
    file's signal files relative to its own folder), in the order of first appearance, each
    scenario once; the longest recorded ``duration_s`` and the largest ``n_sub`` (None when no
    file records one).  What ``simulate --gains A.yaml --gains B.yaml`` runs every file on, so
    that their runs compare on the same inputs.  A recorded scenario that no longer builds (a
    moved signal file) → one-line :class:`GainFileError` naming the file."""
    specs, durations, n_subs = [], [], []
    for g in files:
        prov = g.doc.provenance
        if prov.scenarios:
            durations.append(prov.duration_s or DEFAULT_DURATION_S)
            n_subs.append(prov.n_sub or DEFAULT_N_SUB)
        specs += [(g, s) for s in prov.scenarios]
    duration = max(durations, default=None)
    out = []
    for g, s in specs:
        try:
            sc = s.build(duration or DEFAULT_DURATION_S, g.path.parent)
        except (ValueError, ScenarioError) as exc:
            raise GainFileError(f"{g.path}: provenance.scenarios: {exc}") from None
        if sc not in out:
            out.append(sc)
    return out, duration, max(n_subs, default=None)
