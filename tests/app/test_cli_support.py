"""What the commands share (app/cli_support.py), called directly: NAME=VALUE and number
parsing with the flag, value and allowed range in the one-line error, strict JSON output."""

from __future__ import annotations

import json

import click
import pytest

from ehfls_tune.app.cli_support import (
    CONTROLLER_NAMES,
    LARGE_OUTPUT_BYTES,
    UserError,
    announce,
    echo_json,
    parse_assignments,
    parse_gains,
    parse_number,
)
from ehfls_tune.control import GainError
from ehfls_tune.errors import BadInput


def test_assignments_and_gains():
    assert parse_assignments(("a=1", " b = x=y "), "option") == {"a": "1", "b": "x=y"}
    with pytest.raises(UserError, match=r"--option 'a1': expected NAME=VALUE"):
        parse_assignments(("a1",), "option")
    assert parse_gains("pi", ("kp=1e-4", "ki=0")) == {"kp": 1e-4, "ki": 0.0}
    with pytest.raises(UserError, match=r"--gain kp='x' is not a number; allowed: finite values >= 0"):
        parse_gains("pi", ("kp=x",))
    for bad in ("-1", "inf", "nan"):
        with pytest.raises(UserError, match=rf"--gain kp='{bad}' is out of domain"):
            parse_gains("pi", (f"kp={bad}",))
    with pytest.raises(GainError, match=r"unknown gain 'h' for controller 'pi'"):
        parse_gains("pi", ("h=1",))


def test_parse_number_names_flag_value_and_range():
    assert parse_number("--tol", "1e-3", 0, 1) == 1e-3
    assert parse_number("--n", "4", 1, 10, integer=True) == 4
    with pytest.raises(UserError, match=r"--tol 'abc' is not a number; allowed: 0\.\.1$"):
        parse_number("--tol", "abc", 0, 1)
    with pytest.raises(UserError, match=r"--tol '2' is out of range; allowed: values 0\.\.1$"):
        parse_number("--tol", "2", 0, 1)
    with pytest.raises(UserError, match=r"--n '2\.5' is out of range; allowed: integers 1\.\.10$"):
        parse_number("--n", "2.5", 1, 10, integer=True)


def test_user_error_is_one_line_exit_2_and_a_bad_input(capsys):
    err = UserError("bad key 'a\nb'")
    assert err.exit_code == 2 and isinstance(err, BadInput) and isinstance(err, click.ClickException)
    err.show()
    assert capsys.readouterr().err == "ehfls-tune: error: bad key 'a\\nb'\n"


def test_echo_json_is_strict(capsys, tmp_path):
    import numpy as np

    echo_json({"x": float("nan"), "y": (1, np.float64(2.5)), "p": tmp_path, 3: float("inf")})
    assert json.loads(capsys.readouterr().out) == {"x": None, "y": [1, 2.5], "p": str(tmp_path), "3": None}


def test_announce_only_large_outputs(capsys):
    say = announce("big.csv")
    say(LARGE_OUTPUT_BYTES)
    assert capsys.readouterr().err == ""
    say(3 * LARGE_OUTPUT_BYTES)
    assert capsys.readouterr().err == "writing big.csv: about 150 MB\n"
    assert {"pi", "abc", "rasmc"} <= set(CONTROLLER_NAMES.split(", "))
