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
from test_one_writer import stored_numbers, study_file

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
