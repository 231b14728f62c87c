"""What the commands of ``ehfls-tune`` share: the one-line user error (exit status 2), the
parsing of NAME=VALUE flags and numbers, and the messages of large outputs and interrupts."""

from __future__ import annotations

import math
import sys

import click

from ..control import CONTROLLERS, get_controller
from ..errors import BadInput

__all__ = [
    "UserError",
    "parse_assignments",
    "parse_gains",
    "LARGE_OUTPUT_BYTES",
    "announce",
    "abandoned",
    "interrupted_outside_batch",
    "results_interrupted",
    "parse_number",
    "CONTROLLER_NAMES",
    "echo_json",
]


class UserError(click.ClickException, BadInput):
    """A bad command-line value or combination of flags: one line, exit status 2 (Click shows it;
    it is also a :class:`~ehfls_tune.errors.BadInput`, so ``except EhflsError`` sees it)."""

    exit_code = 2

    def show(self, file=None) -> None:  # noqa: D102 - one line, no "Error:" banner noise
        line = "".join(
            repr(c)[1:-1] if len(c.splitlines()) != 1 or c.splitlines()[0] != c else c
            for c in self.format_message()
        )  # line breaks inside keys or values escaped
        click.echo(f"ehfls-tune: error: {line}", err=True)


def parse_assignments(items: tuple[str, ...], what: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items:
        if "=" not in item:
            raise UserError(f"--{what} {item!r}: expected NAME=VALUE")
        name, value = item.split("=", 1)
        out[name.strip()] = value.strip()
    return out


def parse_gains(controller: str, items: tuple[str, ...]) -> dict[str, float]:
    spec = get_controller(controller)
    gains: dict[str, float] = {}
    for name, text in parse_assignments(items, "gain").items():
        spec.gain(name)
        try:
            value = float(text)
        except ValueError:
            raise UserError(f"--gain {name}={text!r} is not a number; allowed: finite values >= 0") from None
        if not math.isfinite(value) or value < 0:
            raise UserError(f"--gain {name}={text!r} is out of domain; allowed: finite values >= 0")
        gains[name] = value
    return gains


#: outputs larger than this announce their size on stderr before they are written
LARGE_OUTPUT_BYTES = 50_000_000


def announce(path):
    """Callback printing an output's estimated size on stderr when it is large."""

    def say(size: int) -> None:
        if size > LARGE_OUTPUT_BYTES:
            click.echo(f"writing {path}: about {size / 1e6:.0f} MB", err=True)

    return say


def abandoned() -> None:
    click.echo(
        "ehfls-tune: interrupted twice: abandoned the batch in progress (its trials are marked FAIL); "
        "finished trials are kept in the storage — rerun to continue",
        err=True,
    )
    sys.exit(130)


def interrupted_outside_batch() -> None:
    """A first SIGINT/SIGTERM outside the search loop (opening the study, the local phase):
    a plain KeyboardInterrupt — no batch was abandoned."""
    click.echo(
        "ehfls-tune: interrupted (outside a batch): finished trials are kept in the storage and no "
        "file was half-written — rerun to continue",
        err=True,
    )
    sys.exit(130)


def results_interrupted(exc) -> None:
    """SIGINT/SIGTERM while ``run`` wrote its results folder (app/run.py ResultsInterrupted)."""
    kept = f"its {exc.n_complete} complete trials" if exc.n_complete >= 0 else "its finished trials"
    folder = (
        "the folder was written completely"
        if exc.committed
        else "the folder was left as it was (its files are replaced together) — rerun to write it"
    )
    click.echo(
        f"ehfls-tune: interrupted while writing {exc.out}/: study {exc.study_name!r} keeps {kept} in the "
        f"storage; {folder}",
        err=True,
    )
    sys.exit(130)


def parse_number(flag: str, text: str, lo: float, hi: float, integer: bool = False) -> float:
    try:
        value = float(text)
    except ValueError:
        raise UserError(f"{flag} {text!r} is not a number; allowed: {lo:g}..{hi:g}") from None
    if not math.isfinite(value) or not lo <= value <= hi or (integer and value != int(value)):
        kind = "integers" if integer else "values"
        raise UserError(f"{flag} {text!r} is out of range; allowed: {kind} {lo:g}..{hi:g}")
    return value


#: the ``--controller`` help: the registered controllers (built in: pi, abc, rasmc)
CONTROLLER_NAMES = ", ".join(CONTROLLERS)


def _strict(x):
    """``x`` with non-finite floats as None, tuples as lists and paths as strings (strict JSON)."""
    import math
    from pathlib import PurePath

    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {str(k): _strict(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_strict(v) for v in x]
    if isinstance(x, PurePath):
        return str(x)
    if hasattr(x, "item") and not isinstance(x, (str, bytes)):  # numpy scalars
        return _strict(x.item())
    return x


def echo_json(obj) -> None:
    """Print ``obj`` as one strict JSON object on stdout (NaN/inf → null): what ``--json`` prints."""
    import json

    click.echo(json.dumps(_strict(obj), allow_nan=False))
