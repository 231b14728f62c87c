"""A single SIGTERM (or Ctrl-C) while `run` writes its results folder, after the search
(issue 21, class 7): it is the first signal, so the command says so — not "interrupted
twice: abandoned the batch" — keeps the trials, and leaves the folder either complete or
exactly as it was (its files are renamed into place together); a rerun finishes it.

The signal is sent by the process to itself from a patched writer hook (a figure writer
while the files are staged, or the first rename of the commit), so the test is
deterministic: no sleeps, no timing.
"""

from __future__ import annotations

import hashlib
import subprocess
import sys
import textwrap

import pytest

from studies import stored_numbers, study_file

#: runs the CLI with SIGTERM sent from inside write_results: "stage" while a figure is
#: written (files staged, none renamed), "commit" at the first rename of the staged files
WRAPPER = textwrap.dedent(
    """
    import os, signal, sys
    mode = sys.argv.pop(1)
    if mode == "stage":
        from ehfls_tune.report import study_figures
        _fig = study_figures.convergence_figure
        def convergence_figure(*a, **k):
            os.kill(os.getpid(), signal.SIGTERM)
            return _fig(*a, **k)
        study_figures.convergence_figure = convergence_figure
    elif mode == "commit":
        from ehfls_tune import safe_io
        _replace, sent = os.replace, []
        def replace(src, dst, *a, **k):
            if str(dst).endswith("study.json") and safe_io._group() is None and not sent:
                sent.append(1)
                os.kill(os.getpid(), signal.SIGTERM)  # held back until every file is renamed
            return _replace(src, dst, *a, **k)
        safe_io.os.replace = replace
    from ehfls_tune.cli import main
    sys.argv[0] = "ehfls-tune"
    main()
    """
)


def run(mode, args):
    return subprocess.run(
        [sys.executable, "-c", WRAPPER, mode, *args], capture_output=True, text=True, timeout=600
    )


def files_of(folder):
    """sha256 of every file of the folder but its storage."""
    return {
        f.name: hashlib.sha256(f.read_bytes()).hexdigest()
        for f in sorted(folder.iterdir())
        if f.is_file() and not f.name.startswith("study.db")
    }


def one_interrupt_line(r, needle):
    assert r.returncode == 130, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert "twice" not in r.stderr and "abandoned" not in r.stderr, r.stderr
    assert needle in lines[0], lines[0]
    return lines[0]


@pytest.mark.slow
def test_sigterm_while_the_first_results_are_written_leaves_no_folder_and_a_rerun_writes_it(tmp_path):
    p = study_file(tmp_path, "stw", n_trials=8, sampler="random")
    res = tmp_path / "res"
    folder, url = res / "stw", f"sqlite:///{res / 'stw' / 'study.db'}"
    args = ["run", str(p), "--results-dir", str(res), "--quiet"]
    r = run("stage", args)
    line = one_interrupt_line(r, f"interrupted while writing {folder}/")
    assert "keeps its 8 complete trials in the storage" in line and "left as it was" in line
    assert stored_numbers(url, "stw") == list(range(8))  # the trials are kept
    assert files_of(folder) == {}  # nothing half-written, no temp file left
    r = run("none", args)  # a rerun finishes it
    assert r.returncode == 0 and "0 new trials" in r.stdout, r.stderr
    assert {"study.json", "trials.csv", "summary.md", "best.yaml", "convergence.png"} <= set(files_of(folder))
    r = run("none", args)
    assert r.returncode == 0 and "is up to date" in r.stdout, r.stderr


@pytest.mark.slow
def test_sigterm_while_results_are_rewritten_leaves_the_old_folder_or_the_complete_new_one(tmp_path):
    p = study_file(tmp_path, "stx", n_trials=8, sampler="random")
    res = tmp_path / "res"
    folder, url = res / "stx", f"sqlite:///{res / 'stx' / 'study.db'}"
    args = ["run", str(p), "--results-dir", str(res), "--quiet"]
    assert run("none", args).returncode == 0
    old = files_of(folder)
    # interrupted while the files are staged: the folder stays exactly as it was
    r = run("stage", [*args, "--n-trials", "12"])
    one_interrupt_line(r, "keeps its 12 complete trials in the storage; the folder was left as it was")
    assert files_of(folder) == old and stored_numbers(url, "stx") == list(range(12))
    # interrupted at the first rename: the signal waits for the others, the folder is complete
    r = run("commit", [*args, "--n-trials", "12"])
    one_interrupt_line(r, "the folder was written completely")
    new = files_of(folder)
    assert new.keys() == old.keys() and new["trials.csv"] != old["trials.csv"]
    assert (folder / "trials.csv").read_text().count("\n") == 13  # header + 12 trials
    r = run("none", [*args, "--n-trials", "12"])
    assert r.returncode == 0 and "is up to date" in r.stdout, r.stderr
    assert files_of(folder) == new


# ------------------------------------------------------------------ the pieces, in process


def test_files_written_together_are_all_replaced_or_none(tmp_path):
    from ehfls_tune.safe_io import atomic_write_text, written_together

    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text("old a")
    with pytest.raises(KeyboardInterrupt):
        with written_together() as group:
            atomic_write_text(a, "new a")
            assert a.read_text() == "old a"  # staged, not yet renamed
            raise KeyboardInterrupt  # as SIGTERM would, before b is written
    assert not group.committed and a.read_text() == "old a" and sorted(tmp_path.iterdir()) == [a]
    with written_together() as group:
        atomic_write_text(a, "new a")
        with written_together():  # nested: renamed with the outer block
            atomic_write_text(b, "new b")
        assert not b.exists()
    assert group.committed and (a.read_text(), b.read_text()) == ("new a", "new b")
    assert sorted(tmp_path.iterdir()) == [a, b]  # no temp file left


def test_a_signal_during_the_renames_is_held_back_until_they_are_done(tmp_path, monkeypatch):
    import os
    import signal

    from ehfls_tune import safe_io

    files = [tmp_path / f"f{i}.txt" for i in range(3)]
    real, seen = os.replace, []

    def replace(src, dst):
        if not seen:
            os.kill(os.getpid(), signal.SIGINT)  # Python's handler: KeyboardInterrupt
        seen.append(dst)
        real(src, dst)

    monkeypatch.setattr(safe_io.os, "replace", replace)
    with pytest.raises(KeyboardInterrupt):
        with safe_io.written_together() as group:
            for f in files:
                safe_io.atomic_write_text(f, f.name)
    assert group.committed and len(seen) == 3  # every rename done, then the signal
    assert [f.read_text() for f in files] == [f.name for f in files]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handler restored


@pytest.mark.parametrize(
    "raised, line",
    [
        ("abandoned", "interrupted twice: abandoned the batch in progress"),
        ("plain", "interrupted (outside a batch): finished trials are kept in the storage"),
        ("writing", "interrupted while writing res/x/: study 'x' keeps its 5 complete trials"),
    ],
)
def test_each_interrupt_says_where_it_stopped(monkeypatch, tmp_path, raised, line):
    from pathlib import Path

    from click.testing import CliRunner

    from ehfls_tune.app import run as run_mod
    from ehfls_tune.cli import main
    from ehfls_tune.tuning.search.interrupt import Abandoned

    exc = {
        "abandoned": Abandoned(),
        "plain": KeyboardInterrupt(),
        "writing": run_mod.ResultsInterrupted("x", Path("res/x"), 5, committed=False),
    }[raised]

    def interrupted(*a, **k):
        raise exc

    monkeypatch.setattr(run_mod, "run_study", interrupted)
    r = CliRunner().invoke(main, ["run", str(tmp_path / "x.yaml")])
    assert r.exit_code == 130 and len(r.output.strip().splitlines()) == 1, r.output
    assert line in r.output, r.output
