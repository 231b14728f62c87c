"""A study's warm start (``optimizer: {warm_start: FILE.yaml | RESULTS_DIR}``): the tuned
gains of a gain file, or of a results folder's ``best.yaml``, for the default search's
first generation (:func:`~ehfls_tune.tuning.search.cmaes_search.run_cma_search`).

The path is relative to the study file's folder.  The file must be a valid gain file
(:func:`~ehfls_tune.rig.gainfile.load_gain_file`: checksum, units) of the study's
controller; every refusal is a one-line :class:`~ehfls_tune.tuning.spec.study_file.StudyError`
naming the study file and the key.  Values outside the study's ranges are clipped to them
by the search.
"""

from __future__ import annotations

from pathlib import Path

from ..rig.gainfile import GainFileError, load_gain_file
from ..tuning.spec.study_file import StudyError, StudySpec

__all__ = ["load_warm_start"]


def load_warm_start(
    spec: StudySpec, base: Path, study_file: str | Path | None = None
) -> dict[str, float] | None:
    """The warm start's tuned gains {name: value}, or None when the study names none."""
    given = spec.optimizer.warm_start
    if given is None:
        return None
    where = f"{study_file or spec.name}: optimizer.warm_start"
    path = Path(base) / given
    if path.is_dir():
        path = path / "best.yaml"
        if not path.is_file():
            raise StudyError(
                f"{where}: {path.parent} is a folder without best.yaml (a results folder has one)"
            )
    elif not path.is_file():
        raise StudyError(f"{where}: {path} does not exist (a gain file, or a results folder with best.yaml)")
    try:
        loaded = load_gain_file(path)
    except GainFileError as exc:
        raise StudyError(f"{where}: {exc}") from None
    if loaded.controller != spec.controller:
        raise StudyError(
            f"{where}: {path} holds {loaded.controller} gains; the study tunes {spec.controller}"
        )
    missing = [n for n in spec.tune if n not in loaded.gains]
    if missing:
        raise StudyError(f"{where}: {path} has no gain {', '.join(missing)}")
    return {n: float(loaded.gains[n]) for n in spec.tune}
