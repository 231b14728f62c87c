"""One error root (ehfls_tune/errors.py): every exception class of the package derives from
:class:`EhflsError` through one of its kinds and keeps its builtin base; the command line maps
the root to one line and exit status 2 without naming any class, interrupts to 130."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import pytest
from click.testing import CliRunner

import ehfls_tune
from ehfls_tune.cli import main
from ehfls_tune.errors import (
    BadInput,
    CertificateFailure,
    ComputeFailure,
    EhflsError,
    Interrupted,
    StorageFailure,
)

KINDS = (BadInput, StorageFailure, CertificateFailure, ComputeFailure, Interrupted)


def package_exception_classes() -> dict[str, type[BaseException]]:
    """Every public exception class defined in a module of the package (imported, so
    inherited bases are resolved), by ``module.Name``."""
    out = {}
    for info in pkgutil.walk_packages(ehfls_tune.__path__, "ehfls_tune."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if (
                inspect.isclass(obj)
                and issubclass(obj, BaseException)
                and obj.__module__ == info.name
                and not name.startswith("_")
            ):
                out[f"{info.name}.{name}"] = obj
    return out


def test_every_exception_class_of_the_package_has_the_one_root():
    classes = package_exception_classes()
    assert len(classes) >= 27  # the 27 classes of before the root, plus the kinds
    without = sorted(name for name, cls in classes.items() if not issubclass(cls, EhflsError))
    assert without == [], f"exception classes without ehfls_tune.errors.EhflsError: {without}"
    for name, cls in classes.items():
        if cls is not EhflsError:
            assert issubclass(cls, KINDS), f"{name} derives from the root directly, not from one of its kinds"


@pytest.mark.parametrize(
    ("dotted", "builtin", "kind"),
    [
        ("ehfls_tune.control.GainError", ValueError, BadInput),
        ("ehfls_tune.model.scenarios.ScenarioError", ValueError, BadInput),
        ("ehfls_tune.tuning.spec.study_file.StudyError", ValueError, BadInput),
        ("ehfls_tune.safe_io.InputError", ValueError, BadInput),
        ("ehfls_tune.rig.gainfile.GainFileError", ValueError, BadInput),
        ("ehfls_tune.calibration.fit.PoorFitError", ValueError, BadInput),
        ("ehfls_tune.app.cli_support.UserError", ValueError, BadInput),
        ("ehfls_tune.tuning.store.storage.StorageError", RuntimeError, StorageFailure),
        ("ehfls_tune.tuning.store.writer_lock.StudyBusy", RuntimeError, StorageFailure),
        ("ehfls_tune.tuning.search.study.StudyMismatch", RuntimeError, StorageFailure),
        ("ehfls_tune.tuning.results.evidence.EvidenceError", ValueError, CertificateFailure),
        ("ehfls_tune.codegen.verify.CodeStampError", ValueError, CertificateFailure),
        ("ehfls_tune.tuning.problem.cluster.ClusterError", RuntimeError, ComputeFailure),
        ("ehfls_tune.codegen.loop.BuildError", RuntimeError, ComputeFailure),
        ("ehfls_tune.tuning.search.interrupt.Abandoned", KeyboardInterrupt, Interrupted),
        ("ehfls_tune.app.run.ResultsInterrupted", KeyboardInterrupt, Interrupted),
    ],
)
def test_each_class_keeps_its_builtin_base_and_its_kind(dotted, builtin, kind):
    module, name = dotted.rsplit(".", 1)
    cls = getattr(importlib.import_module(module), name)
    assert issubclass(cls, builtin) and issubclass(cls, kind) and issubclass(cls, EhflsError)


def test_interrupts_are_not_caught_by_except_exception():
    from ehfls_tune.tuning.search.interrupt import Abandoned

    with pytest.raises(Abandoned):
        try:
            raise Abandoned
        except Exception:  # noqa: BLE001 - what must not catch an interrupt
            pytest.fail("except Exception caught an interrupt")
    assert not issubclass(Interrupted, Exception)
    assert all(issubclass(k, Exception) for k in KINDS if k is not Interrupted)


def test_the_root_is_never_raised_itself_and_every_subclass_has_a_builtin_kind():
    with pytest.raises(TypeError, match="root only"):
        EhflsError("x")
    with pytest.raises(TypeError, match="neither from Exception nor from KeyboardInterrupt"):
        type("Loose", (EhflsError,), {})
    assert str(BadInput("a.yaml: key x: allowed 0..1")) == "a.yaml: key x: allowed 0..1"


def test_the_yaml_loader_errors_land_on_the_root():
    from ehfls_tune.safe_io import load_yaml_text

    for text, needle in (
        ("seed: " + "9" * 5000, "integer of 5000 digits is out of range"),
        ("seed: 2020-13-45", "a date or time out of range (month must be in 1..12)"),
        ("seed: 0000-01-01", "a date or time out of range (year 0 is out of range)"),
        ("a: [1, 2", "not valid YAML"),
        ("a: &x 1\nb: *x", "anchors"),
    ):
        with pytest.raises(EhflsError, match=r".") as info:
            load_yaml_text(text, "s.yaml")
        assert isinstance(info.value, BadInput) and needle in str(info.value), str(info.value)
        assert str(info.value).startswith("s.yaml: ") and "\n" not in str(info.value)


@pytest.mark.parametrize(
    "kind", [BadInput, StorageFailure, CertificateFailure, ComputeFailure], ids=lambda k: k.__name__
)
def test_the_cli_maps_every_kind_to_one_line_and_exit_2(monkeypatch, kind):
    """A command that meets any error of the package — of a kind no command names — ends in
    its one-line message and exit status 2, no traceback."""
    import ehfls_tune.control.listing as listing

    def fail(controller):
        raise kind(f"{controller}: something the user can fix; allowed: pi, abc, rasmc")

    monkeypatch.setattr(listing, "gain_records", fail)
    r = CliRunner().invoke(main, ["gains", "--controller", "pi"])
    assert r.exit_code == 2, r.output
    assert r.output.strip().splitlines() == [
        "ehfls-tune: error: pi: something the user can fix; allowed: pi, abc, rasmc"
    ]
    assert "Traceback" not in r.output


def test_the_cli_maps_an_interrupt_to_exit_130(monkeypatch):
    import ehfls_tune.control.listing as listing
    from ehfls_tune.tuning.search.interrupt import Abandoned

    def interrupted(controller):
        raise Abandoned

    monkeypatch.setattr(listing, "gain_records", interrupted)
    r = CliRunner().invoke(main, ["gains", "--controller", "pi"])
    assert r.exit_code == 130, r.output
    assert "ehfls-tune: interrupted" in r.output and "error" not in r.output


def test_the_cli_lists_no_error_class():
    """The command modules catch the root once (cli.py), never a list of error classes; what
    they still name is an interrupt (its own message, exit 130) or an error whose message they
    extend (``frequency``: the gain file's name before a GainError)."""
    import ast
    from pathlib import Path

    classes = {cls.__name__: cls for cls in package_exception_classes().values()}
    root = Path(ehfls_tune.__file__).parent
    named = []
    app = root / "app"
    for path in [
        root / "cli.py",
        app / "cli_support.py",
        app / "simulate_files.py",
        *sorted(app.glob("commands_*.py")),
    ]:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ExceptHandler) and node.type is not None:
                for n in ast.walk(node.type):
                    cls = classes.get(n.id) if isinstance(n, ast.Name) else None
                    if cls is not None and cls is not EhflsError and not issubclass(cls, Interrupted):
                        named.append((path.name, cls.__name__))
    assert named == [("commands_rig.py", "GainError")], named
