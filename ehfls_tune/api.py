"""The small public API for notebooks and scripts: open a results folder, look at it, replay it.

    from ehfls_tune.api import open_results, open_comparison
    r = open_results("results/rasmc_pareto")
    r.pareto()                      # feasible Pareto front (DataFrame)
    knee = r.knee()                 # a trials.csv row
    res = r.replay(knee.number)     # SimulationResult with traces on the study's scenarios
    res.trace_frame(0, 0)           # force, reference, error, valve voltage, …
    r.export(knee.number, "rasmc.yaml")

Everything here delegates to the toolkit's own functions (``rig.export.load_results`` /
``pick_trial`` / ``export``, ``tuning.results.pareto_mask``, ``TuningProblem``): the
selection rules (best, knee) and the numbers are exactly those of ``ehfls-tune``.
See ``docs/api.md``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cached_property
from pathlib import Path

import pandas as pd

from .model.paper_tables import PAPER_TABLES
from .rig import export as _export
from .safe_io import MAX_TABLE_BYTES, InputError, load_yaml_file, read_csv_file, read_text_file
from .sim.simulate import SimulationResult, simulate
from .tuning.problem.tuning_problem import Evaluation, TuningProblem
from .tuning.results.trials import pareto_mask
from .tuning.spec.study_file import StudySpec

__all__ = ["StudyResults", "ComparisonResults", "open_results", "open_comparison", "trace_frames", "cluster"]

#: the toolkit's messages name CLI flags; raised from the API they name its own arguments
_API_WORDS = (
    ("--trial N --force", "trial_number=N, force=True"),
    ("--knee", "knee()"),
    ("--best", "best()"),
    ("--force", "force=True"),
    ("--format", "fmt"),
    ("--trial", "trial_number"),
    ("-o '", "path '"),
    ("another -o", "another path"),
)


def _api_error(exc: Exception) -> Exception:
    """The same exception type with CLI flag names replaced by this API's arguments."""
    msg = str(exc)
    for flag, arg in _API_WORDS:
        msg = msg.replace(flag, arg)
    return type(exc)(msg)


def _path(path, what: str = "path") -> Path:
    if not isinstance(path, (str, os.PathLike)) or (isinstance(path, str) and not path):
        raise _export.ExportError(f"{what}: {path!r:.60}; expected a file or folder path (str or Path)")
    return Path(path)


def _trial_number(number) -> int:
    """A trial number as given to the API: an integer (or an integral float) >= 0."""
    import numbers

    ok = isinstance(number, numbers.Integral) or (isinstance(number, float) and number.is_integer())
    if isinstance(number, bool) or not ok or number < 0:
        raise _export.ExportError(f"trial_number: {number!r:.60}; expected a trial number (an integer >= 0)")
    return int(number)


class StudyResults:
    """A single-controller results folder ``results/<study>/`` (study.json + trials.csv)."""

    def __init__(self, path: str | Path) -> None:
        self.path = _path(path)
        spec, base, trials = _export.load_results(self.path)
        self.spec: StudySpec = spec
        self.base_dir: Path = base
        #: every trial, one row each (trials.csv read with exact round-trip floats)
        self.trials: pd.DataFrame = trials
        meta = json.loads(read_text_file(self.path / "study.json", "study.json"))
        #: the study name as stored (e.g. ``compare_controllers-pi``); falls back to the folder name
        self.name: str = meta.get("study_name") or self.path.name

    def __repr__(self) -> str:
        return (
            f"StudyResults({str(self.path)!r}: {self.spec.controller}, {len(self.trials)} trials, "
            f"objectives {', '.join(self.objective_names)})"
        )

    # ------------------------------------------------------------------ trials
    @property
    def controller(self) -> str:
        return self.spec.controller

    @property
    def objective_names(self) -> list[str]:
        """Objective columns of trials.csv, in the study's order (e.g. ``rmse_mean``)."""
        return [o.label for o in self.spec.objectives]

    @property
    def constraint_names(self) -> list[str]:
        """Constraint names (columns ``g_<name>``; ``diverged`` is always first)."""
        return [c[2:] for c in self.trials.columns if c.startswith("g_")]

    @property
    def gain_names(self) -> list[str]:
        """The tuned gains (columns of trials.csv)."""
        return list(self.spec.tune)

    @property
    def is_multi_objective(self) -> bool:
        return len(self.objective_names) > 1

    def feasible(self) -> pd.DataFrame:
        """Complete trials that meet every constraint."""
        return self.trials[self.trials.feasible]

    def pareto(self) -> pd.DataFrame:
        """The feasible Pareto front (non-dominated feasible trials), sorted by the first
        objective.  For a single objective: the feasible trial(s) with the lowest value."""
        feas = self.feasible()
        if feas.empty:
            return feas
        front = feas[pareto_mask(feas[self.objective_names].to_numpy(float))]
        return front.sort_values(self.objective_names[0])

    def knee(self) -> pd.Series:
        """The knee of the feasible front (multi-objective studies only)."""
        return self._pick(None, knee=True)

    def best(self) -> pd.Series:
        """The best feasible trial: lowest objective, or the knee for several objectives
        (what ``best.yaml`` and ``ehfls-tune export --best`` hold)."""
        return self._pick(None, knee=False)

    def trial(self, number: int) -> pd.Series:
        """One trial's row of trials.csv."""
        return self._pick(_trial_number(number), knee=False)

    def _pick(self, number: int | None, knee: bool) -> pd.Series:
        try:
            return _export.pick_trial(self.trials, self.spec, number, knee=knee)
        except _export.ExportError as exc:
            raise _api_error(exc) from None

    def _number(self, trial_number: int | None) -> int:
        return int(self.best()["number"]) if trial_number is None else _trial_number(trial_number)

    def gains(self, trial_number: int | None = None) -> dict[str, float]:
        """Complete gain set of a trial (tuned + fixed + defaults); None = the best trial."""
        row = self.trial(self._number(trial_number))
        return self.problem().gains_of({n: float(row[n]) for n in self.gain_names})

    # ------------------------------------------------------------------ simulation
    def problem(self) -> TuningProblem:
        """The study's :class:`TuningProblem` (scenarios built once, cached)."""
        return self._problem

    @cached_property
    def _problem(self) -> TuningProblem:
        return _export.study_problem(self.spec, self.base_dir, self.path)

    @property
    def scenario_labels(self) -> list[str]:
        """Labels of the scenario instances (``reference/disturbance/sensors`` …)."""
        return list(self.problem().instances.labels)

    def evaluate(self, trial_number: int | None = None, traces: bool = True) -> Evaluation:
        """Re-evaluate a trial on the study's scenarios (objectives F, constraints G, result)."""
        return self.problem().evaluate_gains([self.gains(trial_number)], traces=traces)

    def replay(
        self,
        trial_number: int | None = None,
        *,
        delay_samples: int | None = None,
        extra_gain: float | None = None,
    ) -> SimulationResult:
        """Re-simulate a trial (None = the best) on every scenario instance of the study,
        with time traces: ``replay(n).trace_frame(0, j)`` is instance ``j``.
        ``delay_samples`` (0..4) replaces every scenario's computation delay and
        ``extra_gain`` (a factor, 1 = none) multiplies the valve command before the clip —
        what one more sample of delay, or a gain margin, does to the tuned loop."""
        if delay_samples is None and extra_gain is None:
            return self.evaluate(trial_number, traces=True).result
        p = self.problem()
        return simulate(
            p.controller,
            [self.gains(trial_number)],
            p.instances,
            options=p.options,
            nominal=p.nominal,
            n_sub=p.spec.n_sub,
            traces=True,
            delay_samples=delay_samples,
            extra_gain=extra_gain,
        )

    @property
    def delay_samples(self) -> int:
        """The timing the study tunes for: the largest computation delay [samples] of its
        scenarios (what its gain files record)."""
        from .tuning.problem.constraints import study_delay_samples

        return study_delay_samples(self.problem().spec)

    def paper(self, traces: bool = False) -> Evaluation | None:
        """The controller's paper preset on the same scenarios (None if it has none)."""
        return self.problem().evaluate_preset("paper", traces=traces)

    # ------------------------------------------------------------------ files
    def best_yaml(self) -> dict | None:
        """best.yaml as a dict (the rig gain-file document), or None if absent."""
        p = self.path / "best.yaml"
        return load_yaml_file(p, "best.yaml") if p.is_file() else None

    def certificates(self) -> dict | None:
        """The ``certificates`` block of best.yaml (None if absent or in an older format)."""
        doc = self.best_yaml()
        return doc.get("certificates") if isinstance(doc, dict) else None

    def export(
        self, trial_number: int | None, path: str | Path, fmt: str | None = None, force: bool = False
    ) -> dict:
        """Write a trial (None = the best) to a rig gain file, exactly as ``ehfls-tune export``
        (refused with :class:`~ehfls_tune.rig.export.ExportError` on violations unless ``force``).
        ``path``'s extension decides the format (``.yaml``/``.yml``, ``.m``, ``.h``); ``fmt``
        (yaml, matlab, c-header), if given, must agree with it."""
        try:
            return _export.export(
                self.path,
                _path(path),
                trial=None if trial_number is None else _trial_number(trial_number),
                fmt=fmt,
                force=force,
            )
        except _export.ExportError as exc:
            raise _api_error(exc) from None


def open_results(path: str | Path) -> StudyResults:
    """Open a results folder (``results/<study>/`` or a comparison's ``<controller>/`` folder)."""
    return StudyResults(path)


@contextmanager
def cluster(address: str, *problems: TuningProblem | StudyResults, quiet: bool = True) -> Iterator:
    """Evaluate the batches of ``problems`` (TuningProblems, or opened results: their
    problem) on a Dask distributed cluster inside the ``with`` block: ``address`` is a
    scheduler ``tcp://host:8786`` or ``local:N`` (N local worker processes).  Results equal
    those of this process bit for bit (docs/distributed.md).  Yields the session
    (``tuning.problem.cluster.Cluster``: ``.calls`` holds the wall and compute seconds per call);
    a bad address, an unreachable scheduler or mismatched workers raise ``ClusterError``.
    To run a whole study on a cluster: ``ehfls_tune.app.run.run_study(path, cluster=address)``."""
    from .tuning.problem.cluster import Cluster

    with Cluster(address, quiet=quiet) as session:
        for p in problems:
            session.attach(p.problem() if isinstance(p, StudyResults) else p)
        yield session


def trace_frames(result: SimulationResult, candidate: int = 0) -> dict[str, pd.DataFrame]:
    """Traces of one candidate on every instance, keyed by instance label."""
    return {lab: result.trace_frame(candidate, j) for j, lab in enumerate(result.instances.labels)}


#: the columns of comparison.csv (app/comparison.py write_comparison)
COMPARISON_COLUMNS = {
    "controller": str,
    "gains": str,
    "scenario": str,
    "peak_error_N": float,
    "rmse_N": float,
    "chattering_energy_V2": float,
    "saturation_fraction": float,
    "diverged": bool,
}


def read_comparison(csv: Path) -> pd.DataFrame:
    """comparison.csv, checked: every column, every cell (a truncated or edited table →
    one-line :class:`~ehfls_tune.rig.export.ExportError` naming the row and column)."""
    try:
        table = read_csv_file(csv, "comparison.csv", MAX_TABLE_BYTES, dtype=str, keep_default_na=False)
    except InputError as exc:
        raise _export.ExportError(str(exc)) from None
    missing = [c for c in COMPARISON_COLUMNS if c not in table.columns]
    if missing or table.empty:
        what = f"missing column(s) {', '.join(missing)}" if missing else "no rows"
        raise _export.ExportError(
            f"{csv}: {what}; expected the table 'run' writes ({', '.join(COMPARISON_COLUMNS)}); rerun the study"
        )
    out = {}
    for col, kind in COMPARISON_COLUMNS.items():
        values = []
        value: str | bool | float
        for i, text in enumerate(table[col]):
            text = str(text).strip()
            where = f"{csv}: row {i + 2}, column {col}: {text!r}"
            if kind is str:
                ok = bool(text) and (col != "gains" or text in ("tuned", "paper"))
                if col == "controller" and ok:
                    ok = text.replace("_", "").replace("-", "").isalnum()
                value = text
            elif kind is bool:
                ok = text in ("True", "False")
                value = text == "True"
            else:
                try:
                    number = float(text)
                    ok = number == number and number >= 0 and number != float("inf")
                    value = number
                except ValueError:
                    ok = False
            if not ok:
                raise _export.ExportError(
                    f"{where} is not what 'run' writes (truncated or edited file?); rerun the study"
                )
            values.append(value)
        out[col] = values
    return pd.DataFrame(out)


class ComparisonResults:
    """A comparison results folder (``results/<name>/``: comparison.csv + one folder per controller)."""

    def __init__(self, path: str | Path) -> None:
        self.path = _path(path)
        csv = self.path / "comparison.csv"
        if not csv.is_file():
            raise _export.ExportError(
                f"{self.path}: not a comparison results folder (needs comparison.csv; "
                "run a study file with 'controllers:' first)"
            )
        #: one row per controller × gains (tuned | paper) × scenario instance
        self.table: pd.DataFrame = read_comparison(csv)
        names = list(dict.fromkeys(self.table.controller))
        folders = sorted(p.name for p in self.path.iterdir() if (p / "study.json").is_file())
        if sorted(names) != folders:
            raise _export.ExportError(
                f"{csv}: lists controller(s) {', '.join(names)} but the folder holds results of "
                f"{', '.join(folders) or 'none'} (truncated or edited table?); rerun the study"
            )
        #: controller name → its sub-study
        self.studies: dict[str, StudyResults] = {c: StudyResults(self.path / c) for c in names}

    def __repr__(self) -> str:
        return f"ComparisonResults({str(self.path)!r}: {', '.join(self.studies)})"

    @property
    def controllers(self) -> list[str]:
        return list(self.studies)

    def tables_2_3(self) -> pd.DataFrame:
        """The paper's Tables 2–3 analogue: peak and RMSE error per controller, gains and
        disturbance (columns ``peak_error_N``, ``rmse_N``, the experimental ``paper_peak_N``,
        ``paper_rmse_N``, plus chattering, saturation and divergence)."""
        t = self.table.copy()
        t["disturbance"] = [s.split("/")[1] if "/" in s else s for s in t.scenario]
        paper = [
            PAPER_TABLES.get((c, d), (float("nan"), float("nan")))
            for c, d in zip(t.controller, t.disturbance)
        ]
        t["paper_peak_N"] = [p[0] for p in paper]
        t["paper_rmse_N"] = [p[1] for p in paper]
        cols = [
            "controller",
            "gains",
            "disturbance",
            "scenario",
            "peak_error_N",
            "rmse_N",
            "paper_peak_N",
            "paper_rmse_N",
            "chattering_energy_V2",
            "saturation_fraction",
            "diverged",
        ]
        return t[cols].reset_index(drop=True)

    def replay(self, paper: bool = True) -> dict[str, dict[str, pd.DataFrame]]:
        """Traces of every controller's best tuned trial (and, if ``paper``, its paper
        gains) on every scenario: ``{scenario label: {"<ctrl> (tuned|paper)": frame}}``."""
        out: dict[str, dict[str, pd.DataFrame]] = {}
        for name, st in self.studies.items():
            runs = []
            if st.feasible().shape[0]:
                runs.append(("tuned", st.replay()))
            ev = st.paper(traces=True) if paper else None
            if ev is not None:
                runs.append(("paper", ev.result))
            for label, res in runs:
                for lab, frame in trace_frames(res).items():
                    out.setdefault(lab, {})[f"{name} ({label})"] = frame
        return out


def open_comparison(path: str | Path) -> ComparisonResults:
    """Open a comparison results folder (``results/compare_controllers``)."""
    return ComparisonResults(path)
