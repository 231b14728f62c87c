"""Who may write a results folder: the folder's own files, ownership.

A results folder ``<root>/<study name>/`` is the evidence of one study.  A run writes into it
only when the folder holds no results yet, or holds results of the *same* study (name and
problem hash, from ``study.json``) that the storage it uses continues (the storage holds at
least the folder's trials, the first one identical).  Anything else is refused with one
line and a way out (``--results-dir``, ``--study-name`` or ``--overwrite``).  When the
folder's storage is missing altogether (committed results: their ``study.db`` is not in
git) the study is rebuilt in the storage from the folder's own ``trials.csv``
(:func:`seed_storage_from_folder`), so the run resumes the committed evidence instead of
replacing it.  Study names and the folder path: :mod:`ehfls_tune.tuning.spec.names`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from ...safe_io import RESULT_FILES
from ..spec.names import FolderError
from .storage import safe_url
from .trials_csv import read_trials_csv

__all__ = ["FolderState", "folder_state", "check_folder_owner"]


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
    from ...safe_io import InputError, read_text_file
    from ..spec.study_file import StudySpec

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
            from ..spec.checks import changed_files, file_digests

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
