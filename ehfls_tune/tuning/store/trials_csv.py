"""Reading a results folder's ``trials.csv`` (one row per trial): a binary, empty or
malformed file is one line naming the file, never a parser traceback."""

from __future__ import annotations

__all__ = ["read_trials_csv"]


from pathlib import Path


def read_trials_csv(path: Path):
    """``trials.csv`` as a DataFrame; a binary, empty or malformed file → ValueError (one line)."""
    import io

    import pandas as pd

    from ...safe_io import read_text_file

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
