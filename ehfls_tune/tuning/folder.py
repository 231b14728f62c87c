"""Who may write a results folder: safe study names, the folder's own files, ownership.

A results folder ``<root>/<study name>/`` is the evidence of one study.  A run writes into it
only when the folder holds no results yet, or holds results of the *same* study (name and
problem hash, from ``study.json``) that the storage it uses continues (the storage holds at
least the folder's trials, the first one identical).  Anything else is refused with one
line and a way out (``--results-dir``, ``--study-name`` or ``--overwrite``).  When the
folder's storage is missing altogether (committed results: their ``study.db`` is not in
git) the study is rebuilt in the storage from the folder's own ``trials.csv``
(:func:`seed_storage_from_folder`), so the run resumes the committed evidence instead of
replacing it.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import BadInput
from ..safe_io import RESULT_FILES, is_result_file  # noqa: F401 - the one list, in the base layer

__all__ = [
    "FolderError",
    "check_study_name",
    "results_path",
    "FolderState",
    "folder_state",
    "read_trials_csv",
    "load_folder",
    "pd_numeric",
    "check_folder_owner",
    "safe_url",
    "seed_storage_from_folder",
    "folder_summary",
]

_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]{0,127}$")


class FolderError(BadInput):
    """A results folder that this run may not write (one line with the way out)."""


def check_study_name(name: str, what: str = "study name") -> str:
    """A study name is one safe path component: letters, digits, ``_ . -``, not starting
    with ``.`` or ``-``, at most 128 characters (no ``..``, ``/``, NUL, empty)."""
    if not isinstance(name, str) or not _NAME.match(name) or "\x00" in name:
        raise FolderError(
            f"{what} {name!r} is not allowed; allowed: 1-128 letters, digits, '_', '.', '-', "
            "starting with a letter, digit or '_'"
        )
    return name


def results_path(root: str | Path, name: str) -> Path:
    """``root/name`` after checking that it stays inside ``root``."""
    check_study_name(name)
    root_p = Path(root)
    out = root_p / name
    if out.resolve().parent != root_p.resolve():
        raise FolderError(f"results folder {str(out)!r} escapes --results-dir {str(root_p)!r}")
    return out


@dataclass
class FolderState:
    """What a results folder already holds."""

    study_name: str | None
    problem_hash: str | None
    n_trials: int
    first_params: dict | None
    file_sha256: dict | None = None

    @property
    def empty(self) -> bool:
        return self.study_name is None and self.n_trials == 0


def folder_state(out: Path) -> FolderState:
    """Read the folder's ``study.json`` and ``trials.csv`` (a damaged file counts as foreign)."""
    meta_p, trials_p = out / "study.json", out / "trials.csv"
    if not meta_p.exists() and not trials_p.exists():
        return FolderState(None, None, 0, None)
    from ..safe_io import InputError, read_text_file
    from .spec import StudySpec

    try:
        meta = json.loads(read_text_file(meta_p, "study.json"))
        spec = StudySpec.model_validate(meta["spec"])
        name = str(meta.get("study_name") or out.name)
        h = meta.get("problem_hash") or spec.problem_hash(Path(meta.get("base_dir", ".")))  # as recorded
    except (InputError, ValueError, KeyError, TypeError):
        return FolderState("(unreadable study.json)", None, 0, None)
    try:
        df = read_trials_csv(trials_p)
    except (InputError, ValueError):
        return FolderState(name, h, -1, None)
    gains = list(spec.tune)
    first = None
    if len(df) and all(g in df.columns for g in gains):
        first = {g: float(df[g].iloc[0]) for g in gains}
    return FolderState(name, h, len(df), first, meta.get("file_sha256"))


def read_trials_csv(path: Path):
    """``trials.csv`` as a DataFrame; a binary, empty or malformed file → ValueError (one line)."""
    import io

    import pandas as pd

    from ..safe_io import read_text_file

    text = read_text_file(path, "trials.csv", max_bytes=512 * 1024 * 1024)
    try:
        df = pd.read_csv(io.StringIO(text))
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError) as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ValueError(f"{path}: not a trials table ({msg})") from None
    missing = [c for c in ("number", "state", "feasible") if c not in df.columns]
    if missing:
        raise ValueError(f"{path}: not a trials table (missing columns {', '.join(missing)})")
    if df.feasible.dtype != bool:
        if len(df) and not set(df.feasible.astype(str)) <= {"True", "False"}:
            raise ValueError(f"{path}: column feasible must hold True/False")
        df["feasible"] = df.feasible.astype(str) == "True"
    if len(df) and not pd.api.types.is_integer_dtype(df.number):
        raise ValueError(f"{path}: column number must hold trial numbers")
    return df


def load_folder(d: Path):
    """(spec, base_dir, trials) of a single-controller results folder; damage → ValueError (one line)."""
    from pydantic import ValidationError

    from ..safe_io import InputError, read_text_file
    from .spec import StudySpec

    meta_p = d / "study.json"
    try:
        meta = json.loads(read_text_file(meta_p, "study.json"))
    except InputError as exc:
        raise ValueError(str(exc)) from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{meta_p}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("spec"), dict):
        raise ValueError(f"{meta_p}: not a study record (needs a 'spec' mapping)")
    try:
        spec = StudySpec.model_validate(meta["spec"])
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(x) for x in err["loc"]) or "(top level)"
        raise ValueError(f"{meta_p}: spec.{loc}: {err['msg']}") from None
    base = meta.get("base_dir", ".")
    if not isinstance(base, str):
        raise ValueError(f"{meta_p}: base_dir must be a path string")
    base = Path(base) if Path(base).is_absolute() else (Path(d) / base).resolve()  # relative to the folder
    spec.with_base(base)
    try:
        df = read_trials_csv(d / "trials.csv")
    except InputError as exc:
        raise ValueError(str(exc)) from None
    need = ["number"] + [o.label for o in spec.objectives] + list(spec.tune)
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise ValueError(f"{d / 'trials.csv'}: missing columns {', '.join(missing)} of study {spec.name!r}")
    bad = [c for c in need if len(df) and not pd_numeric(df[c])]
    if bad:
        raise ValueError(f"{d / 'trials.csv'}: column {bad[0]} holds non-numbers")
    return spec, Path(base), df


def pd_numeric(col) -> bool:
    import pandas as pd

    return pd.api.types.is_numeric_dtype(col)


def _same_params(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(math.isclose(a[k], b[k], rel_tol=1e-12, abs_tol=0) for k in a)


def check_folder_owner(
    out: Path,
    study_name: str,
    problem_hash: str,
    storage_trials: list | None,
    storage: str,
    overwrite: bool = False,
    spec=None,
) -> FolderState:
    """Refuse to write ``out`` when it holds results this run would not continue.

    ``storage_trials``: the study's trials in the storage (None: the storage has no such study).
    Returns the folder state (``seed`` it from trials.csv when the storage lacks the study).
    """
    state = folder_state(out)
    way_out = "nothing written — use --results-dir DIR (or --study-name NEW) for a new folder, or --overwrite to replace them"
    if state.empty and not overwrite:  # the output rule: files of that name not written by a run
        present = [f for f in RESULT_FILES if not f.startswith("study.db") and (out / f).exists()]
        if present:
            raise FolderError(
                f"{out} holds {', '.join(present)} but no study results (no study.json, trials.csv); "
                f"not replaced — {way_out}"
            )
    if state.empty or overwrite:
        return state
    if state.study_name == study_name and state.problem_hash != problem_hash:
        if spec is not None and state.file_sha256:
            from .spec_checks import changed_files, file_digests

            changed = changed_files(spec, state.file_sha256, file_digests(spec, spec._base_dir or Path(".")))
            if changed:
                raise FolderError(
                    f"{out} holds results of study {study_name!r} scored before {changed} changed; {way_out}"
                )
        raise FolderError(
            f"{out} holds results of study {study_name!r} made for another problem definition "
            f"(hash {state.problem_hash}; this file {problem_hash}); {way_out}"
        )
    if state.study_name != study_name:
        raise FolderError(
            f"{out} holds results of another study ({state.study_name!r}, problem hash "
            f"{state.problem_hash}; this run: {study_name!r}, {problem_hash}); {way_out}"
        )
    if state.n_trials < 0:
        raise FolderError(f"{out}/trials.csv is damaged and the folder cannot be continued; {way_out}")
    if not storage_trials:
        return state  # committed results without storage: rebuilt from trials.csv
    n = len(storage_trials)
    first = storage_trials[0].params if n else None
    if n < state.n_trials or (
        state.first_params
        and first is not None
        and not _same_params({k: first.get(k, math.nan) for k in state.first_params}, state.first_params)
    ):
        raise FolderError(
            f"{out} holds {state.n_trials} trials that the storage {safe_url(storage)} does not hold "
            f"(its study {study_name!r} has {n} other trials); {way_out}"
        )
    return state


def safe_url(url: str) -> str:
    """A storage URL without its password."""
    return re.sub(r"(://[^:/@]+):[^@/]*@", r"\1:***@", url)


def _keep_times(trials: list, df) -> None:
    """Give the rebuilt trials the completion times recorded in trials.csv (so convergence
    against wall time and the folder's trials.csv stay what they were)."""
    import datetime as _dt

    if "datetime_complete" not in df.columns:
        return
    evals = df["duration_s"] if "duration_s" in df.columns else [0.0] * len(df)
    for t, stamp, eval_s in zip(trials, df["datetime_complete"], evals):
        try:
            when = _dt.datetime.fromisoformat(str(stamp))
            start = when - _dt.timedelta(seconds=float(eval_s) if math.isfinite(float(eval_s)) else 0.0)
        except (TypeError, ValueError):
            continue
        t.datetime_start, t.datetime_complete = start, when


def seed_storage_from_folder(study, out: Path, problem) -> int:
    """Rebuild a study's storage from the folder's ``trials.csv`` (same numbering, values,
    constraints, per-scenario records); returns the number of trials stored."""
    import numpy as np
    import optuna
    from optuna.trial import TrialState

    from .trial_store import CONSTRAINTS_KEY, RECORD_ATTR

    df = read_trials_csv(out / "trials.csv").sort_values("number")
    dists = problem.space.distributions()
    objectives, constraints = problem.objective_names, problem.constraint_names
    missing = [c for c in constraints if f"g_{c}" not in df.columns]
    if missing:  # e.g. tuned before the default margin requirements (docs/model.md §5)
        raise FolderError(
            f"{out / 'trials.csv'}: no column g_{missing[0]}: these results were tuned without the "
            f"constraint(s) {', '.join(missing)}; start again with --overwrite, or add "
            "'margins: none' to the study file to continue without the default margin requirements"
        )
    per_cols = [c for c in df.columns if "@" in str(c)]
    trials = []
    for _, row in df.iterrows():
        params = {n: float(row[n]) for n in problem.names if n in row and np.isfinite(row[n])}
        params = {n: min(max(v, dists[n].low), dists[n].high) for n, v in params.items()}
        complete = row["state"] == "COMPLETE" and all(np.isfinite(float(row[o])) for o in objectives)
        if complete:
            g = [float(row[f"g_{c}"]) for c in constraints]
            rec = {
                "constraints": g,
                "objectives": [float(row[o]) for o in objectives],
                "per_scenario": {c: float(row[c]) for c in per_cols if np.isfinite(row[c])},
                "origin": "" if not isinstance(row.get("origin"), str) else row["origin"],
                "eval_s": float(row["duration_s"]) if "duration_s" in row else math.nan,
                "imported_from": "trials.csv",
            }
            rec = json.loads(json.dumps(rec, default=float).replace("NaN", "null"))
            trials.append(
                optuna.trial.create_trial(
                    params=params,
                    distributions={n: dists[n] for n in params},
                    values=[float(row[o]) for o in objectives],
                    user_attrs={RECORD_ATTR: rec},
                    system_attrs={CONSTRAINTS_KEY: g},
                )
            )  # Optuna's (and optuna-dashboard's) list
        else:
            trials.append(
                optuna.trial.create_trial(
                    params=params,
                    distributions={n: dists[n] for n in params},
                    state=TrialState.FAIL,
                    user_attrs={
                        "error": str(row.get("error", "failed before the import")),
                        "imported_from": "trials.csv",
                    },
                )
            )
    _keep_times(trials, df)
    study.add_trials(trials)
    runs_csv = out / "local_runs.csv"
    if runs_csv.is_file():  # the local refinements already made (so they are not repeated)
        from ..safe_io import read_csv_file
        from .local import LOCAL_RUNS_ATTR

        runs = read_csv_file(runs_csv, "local_runs.csv").to_dict(orient="records")
        study.set_user_attr(
            LOCAL_RUNS_ATTR, json.loads(json.dumps(runs, default=float).replace("NaN", "null"))
        )
    return len(trials)


def folder_summary(out: Path, objective_names: list[str]) -> dict:
    """The run summary (as ``write_results`` returns it) of an up-to-date folder."""
    from .results import best_trial_number

    df = read_trials_csv(out / "trials.csv")
    info = {
        "n_trials": int(len(df)),
        "n_complete": int((df.state == "COMPLETE").sum()),
        "n_feasible": int(df.feasible.sum()),
    }
    best = best_trial_number(df, objective_names)
    info["best_trial"] = best
    if best is not None:
        row = df[df.number == best].iloc[0]
        info["best"] = {n: float(row[n]) for n in objective_names}
    return info
