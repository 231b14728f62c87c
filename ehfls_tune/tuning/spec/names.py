"""Safe study names and the results folder path: a study name is one path component, the
folder ``<root>/<name>`` stays inside the results root."""

from __future__ import annotations

import re
from pathlib import Path

from ...errors import BadInput

__all__ = ["FolderError", "check_study_name", "results_path"]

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
