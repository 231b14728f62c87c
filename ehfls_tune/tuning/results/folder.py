"""Reading a results folder: the study record and trials of a single-controller folder
(:func:`load_folder`, ``export`` and the comparisons) and the run summary of an up-to-date
folder (:func:`folder_summary`)."""

from __future__ import annotations

import json
from pathlib import Path

from ..store.trials_csv import read_trials_csv
from .trials import best_trial_number

__all__ = ["load_folder", "pd_numeric", "folder_summary"]


def load_folder(d: Path):
    """(spec, base_dir, trials) of a single-controller results folder; damage → ValueError (one line)."""
    from pydantic import ValidationError

    from ...safe_io import InputError, read_text_file
    from ..spec.study_file import StudySpec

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


def folder_summary(out: Path, objective_names: list[str]) -> dict:
    """The run summary (as ``write_results`` returns it) of an up-to-date folder."""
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
