"""Building blocks shared by the file documents (rig gain files, plant files): strict
pydantic models, a finite value with its unit, and the source revision stamped into
their provenance."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path
from typing import Annotated

from pydantic import BaseModel, ConfigDict, StringConstraints, field_validator

__all__ = [
    "Strict",
    "Text",
    "Quantity",
    "first_non_finite",
    "source_revision",
    "NUMERIC_STACK",
    "numeric_stack",
]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


#: a short single-line text (names, keys, revisions): printable, no line breaks
Text = Annotated[str, StringConstraints(max_length=200, pattern=r"^[^\x00-\x1f\x7f]*$")]


class Quantity(Strict):
    # a finite value and its unit ({"value": 1.7e9, "unit": "Pa"}); no docstring: it would
    # enter the committed JSON Schemas as a description
    value: float
    unit: str

    @field_validator("value")
    @classmethod
    def _finite(cls, v: float) -> float:
        if not math.isfinite(v):
            raise ValueError("value must be finite")
        return v


def first_non_finite(data, path: tuple = ()) -> tuple[tuple, float] | None:
    """(key path, value) of the first non-finite float in a loaded document (nested
    mappings, lists, tuples), else None: the one finite check of every file loader."""
    if isinstance(data, float) and not math.isfinite(data):
        return path, data
    items = (
        data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, (list, tuple)) else ()
    )
    for k, v in items:
        hit = first_non_finite(v, (*path, k))
        if hit is not None:
            return hit
    return None


def source_revision() -> str:
    """git revision of the toolkit source (``unknown`` outside a checkout), ``+dirty`` if edited."""
    root = Path(__file__).resolve().parents[1]
    try:
        rev = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--", "ehfls_tune"],
            capture_output=True,
            text=True,
            timeout=5,
        ).stdout.strip()
        return rev + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


#: the packages whose versions decide the numbers a study or gain file holds
NUMERIC_STACK = ("numpy", "scipy", "numba", "casadi", "cvxpy", "clarabel", "optuna", "cmaes", "pandas")


def numeric_stack() -> dict[str, str]:
    """Installed version of every :data:`NUMERIC_STACK` package (``"not installed"`` if absent)
    and of Python: recorded next to the numbers they produced."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for name in NUMERIC_STACK:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out
