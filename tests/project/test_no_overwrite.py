"""Issue 21, class 1: one output rule for every file the toolkit writes (safe_io.guard_output).

For every writer option: the command's own input (also through a symlink and a hard link), a
file of a results folder (a copy of results/quickstart), a foreign existing file, a wrong
extension and an own earlier output without --force are refused — exit 2, one line, no
traceback — and every stored or input file stays byte-identical (sha256 before/after).
New files are written; an own earlier output is replaced with --force; the extension decides
the format.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner
from gainfile_cases import make_gain_file
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from ehfls_tune.cli import main
from ehfls_tune.safe_io import (
    FIGURE_FORMATS,
    FIGURE_MARK,
    TEXT_MARKERS,
    OutputError,
    guard_output,
    is_own_figure,
    own_text,
)

ROOT = Path(__file__).resolve().parents[2]
TRUE_PLANT = ROOT / "studies" / "calibration" / "true_plant.yaml"  # hand-written: not the toolkit's
SMOOTH = [
    f"--gain={k}={v}"
    for k, v in dict(
        h=10.0, beta=1.0, c1=300.0, c2=300.0, k1_bar=9e4, k2_bar=300.0, eps1=0.0, eps2=0.0, eps3=0.0
    ).items()
]
NOTES = "my own notes, not the toolkit's\n"


def snapshot(folder: Path) -> dict:
    return {
        p: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and not p.is_symlink()
    }


def invoke(args) -> object:
    return CliRunner().invoke(main, [str(a) for a in args])


def assert_refused(r, *needles) -> str:
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert r.exit_code == 2, r.output
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert len(lines) == 1, r.output
    assert "Traceback" not in r.output and lines[0].startswith("ehfls-tune: error: ")
    for n in needles:
        assert str(n) in lines[0], (n, lines[0])
    return lines[0]


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """A results folder (copy of results/quickstart), a simulated rig log, a hand-written
    plant file, a gain file, foreign files of every extension and links to the inputs."""
    w = tmp_path_factory.mktemp("no_overwrite")
    shutil.copytree(ROOT / "results" / "quickstart", w / "rq")
    shutil.copy(TRUE_PLANT, w / "plant.yaml")
    make_gain_file(w / "g.yaml")
    r = invoke(
        ["simulate", "--controller", "rasmc", *SMOOTH]  # nominal plant: a mass-only fit fits well
        + ["--reference", "multisine", "--sensors", "rig", "--duration", "1", "--trace", w / "log.csv"]
    )
    assert r.exit_code == 0, r.output
    for ext in ("yaml", "csv", "html", "png", "pdf", "svg", "c"):
        (w / f"foreign.{ext}").write_text(NOTES)
    for name in ("log.csv", "plant.yaml", "g.yaml"):
        stem, ext = name.split(".")
        (w / f"sym_{stem}.{ext}").symlink_to(w / name)
        os.link(w / name, w / f"hard_{stem}.{ext}")
    return w


CAL = ["calibrate", "{W}/log.csv", "--params", "moving_mass_kg"]
SIM = [
    "simulate",
    "--controller",
    "pi",
    "--preset",
    "paper",
    "--duration",
    "0.05",
    "--plant",
    "{W}/plant.yaml",
]
REPORT = ["report", "{W}/rq", "--gain-file", "{W}/g.yaml"]

#: writer option → (command before the option, the option, good extension, bad extension, its input)
WRITERS = {
    "calibrate --plant-out": (CAL, "--plant-out", "yaml", "json", "log.csv"),
    "calibrate --plot": (CAL, "--plot", "png", "jpg", "log.csv"),
    "simulate --trace": (SIM, "--trace", "csv", "txt", "plant.yaml"),
    "simulate --plot": (SIM, "--plot", "svg", "yaml", "plant.yaml"),
    "report -o": (REPORT, "-o", "html", "csv", "g.yaml"),
}


def _args(world, writer, target, force=False):
    before, option, *_ = WRITERS[writer]
    return (
        [str(a).replace("{W}", str(world)) for a in before]
        + [option, target]
        + (["--force"] if force else [])
    )


def _refused(world, writer, target, *needles, force_too=True):
    before = snapshot(world)
    for force in (False, True) if force_too else (False,):
        r = invoke(_args(world, writer, target, force))
        line = assert_refused(r, WRITERS[writer][1], Path(target).name, *needles)
        assert snapshot(world) == before, (writer, target, force)
        assert not list(world.rglob(".*.tmp*"))
    return line


@pytest.mark.parametrize("link", ["", "sym_", "hard_"])
@pytest.mark.parametrize("writer", WRITERS)
def test_the_commands_own_input_is_never_replaced(world, writer, link):
    stem, ext = WRITERS[writer][4].split(".")
    _refused(world, writer, world / f"{link}{stem}.{ext}", "of this command")


@pytest.mark.parametrize("name", ["trials.csv", "best.yaml", "convergence.png", "summary.md", "study.json"])
@pytest.mark.parametrize("writer", WRITERS)
def test_a_results_folder_file_is_never_replaced(world, writer, name):
    _refused(world, writer, world / "rq" / name, "results folder")


def test_a_link_to_a_results_folder_file_names_the_folder_it_points_into(world, tmp_path):
    link = tmp_path / "l.yaml"
    link.symlink_to(world / "rq" / "best.yaml")
    _refused(world, "calibrate --plant-out", link, "a link to", f"results folder {str(world / 'rq')!r}")
    assert link.is_symlink()


@pytest.mark.parametrize("writer", WRITERS)
def test_a_foreign_file_is_never_replaced(world, writer):
    ext = WRITERS[writer][2]
    line = _refused(world, writer, world / f"foreign.{ext}", "not a", "written by ehfls_tune")
    assert NOTES.strip() not in line  # never echo a foreign file's content


@pytest.mark.parametrize("writer", WRITERS)
def test_a_wrong_extension_is_refused(world, writer):
    bad = WRITERS[writer][3]
    _refused(world, writer, world / f"new.{bad}", "allowed", force_too=False)
    assert not (world / f"new.{bad}").exists()
    _refused(world, writer, world / "noext", "no extension", force_too=False)


@pytest.mark.parametrize("writer", WRITERS)
def test_an_own_earlier_output_needs_force(world, writer):
    ext = WRITERS[writer][2]
    target = world / f"own_{writer.split()[0]}_{WRITERS[writer][1].strip('-')}.{ext}"
    r = invoke(_args(world, writer, target))
    assert r.exit_code == 0, r.output
    assert target.is_file()
    _refused(world, writer, target, "--force", force_too=False)
    stamp = target.stat().st_mtime_ns
    inputs = {p: h for p, h in snapshot(world).items() if p != target}
    r = invoke(_args(world, writer, target, force=True))
    assert r.exit_code == 0, r.output
    assert target.stat().st_mtime_ns != stamp  # replaced (atomically: a new file)
    assert {p: h for p, h in snapshot(world).items() if p != target} == inputs


@pytest.mark.parametrize("writer", ["calibrate --plot", "simulate --plot"])
@pytest.mark.parametrize("fmt", list(FIGURE_FORMATS))
def test_the_extension_decides_the_figure_format(world, writer, fmt, tmp_path):
    out = tmp_path / f"fig.{fmt}"
    r = invoke(_args(world, writer, out))
    assert r.exit_code == 0, r.output
    magic = {"png": b"\x89PNG", "pdf": b"%PDF", "svg": b"<?xml"}[fmt]
    assert out.read_bytes().startswith(magic)
    assert is_own_figure(out)


def test_a_simulated_trace_stays_a_rig_log(world):
    from ehfls_tune.calibration.log import load_log

    assert (world / "log.csv").read_text().startswith("# ehfls_tune simulated trace")
    assert load_log(world / "log.csv").n_samples == 1000


# ------------------------------------------------------------------ codegen -o DIR


def test_codegen_never_replaces_hand_written_code(world, tmp_path):
    d = tmp_path / "code"
    d.mkdir()
    (d / "ehfls_pi.c").write_text("/* my hand-written PI for the rig */\n")
    before = snapshot(d)
    for force in (False, True):
        r = invoke(["codegen", "--controller", "pi", "-o", d] + (["--force"] if force else []))
        assert_refused(r, "ehfls_pi.c", "not a generated code written by ehfls_tune")
        assert snapshot(d) == before and not (d / "ehfls_pi.h").exists()


def test_codegen_replaces_its_own_code_only_with_force(tmp_path):
    d = tmp_path / "code"
    r = invoke(["codegen", "--controller", "pi", "-o", d])
    assert r.exit_code == 0, r.output
    before = snapshot(d)
    assert_refused(invoke(["codegen", "--controller", "pi", "-o", d]), "ehfls_pi.h", "--force")
    assert snapshot(d) == before
    r = invoke(["codegen", "--controller", "pi", "-o", d, "--force"])
    assert r.exit_code == 0, r.output
    assert snapshot(d) == before  # the same law: the same bytes


def test_codegen_into_a_results_folder_touches_none_of_its_files(world, tmp_path):
    rq = tmp_path / "rq"
    shutil.copytree(world / "rq", rq)
    (rq / "ehfls_pi.h").write_text(NOTES)  # a foreign file of that name: refused
    before = snapshot(rq)
    assert_refused(invoke(["codegen", "--controller", "pi", "-o", rq, "--force"]), "ehfls_pi.h")
    assert snapshot(rq) == before


# ------------------------------------------------------------------ export, paper-comparison


@pytest.mark.parametrize("target", ["plant.yaml", "foreign.yaml", "log.csv", "rq/trials.csv", "rq/best.yaml"])
def test_export_refuses_every_file_it_did_not_export(world, target):
    before = snapshot(world)
    r = invoke(["export", world / "rq", "-o", world / target, "--force"])
    assert_refused(r, Path(target).name)
    assert snapshot(world) == before


TINY_STEP = ROOT / "tests" / "data" / "results" / "tiny_step"
EXPORT_MARKS = {
    "yaml": "# ehfls_tune rig gain file",
    "matlab": "% generated from the ehfls_tune",
    "c-header": "/* generated from the ehfls_tune",
}
ALL_EXPORT = "allowed: .yaml, .yml, .m, .h (the extension decides the format"

#: -o FILE [--format F] → the format written, or the needles of the refusal (nothing written)
EXPORT_FORMATS = {
    "yaml": ("g.yaml", None, "yaml"),
    "yml": ("g.yml", None, "yaml"),
    "upper case YAML": ("G.YAML", None, "yaml"),
    "matlab": ("g.m", None, "matlab"),
    "c header": ("g.h", None, "c-header"),
    "yaml given": ("g.yaml", "yaml", "yaml"),
    "matlab given": ("g.m", "matlab", "matlab"),
    "c-header given": ("g.h", "c-header", "c-header"),
    "matlab into .yaml": (
        "g.yaml",
        "matlab",
        ["extension '.yaml' not allowed", "allowed: .m ", "--format matlab"],
    ),
    "c-header into .yaml": ("g.yaml", "c-header", ["extension '.yaml'", "allowed: .h "]),
    "c-header into .yml": ("g.yml", "c-header", ["extension '.yml'", "allowed: .h "]),
    "yaml into .m": ("g.m", "yaml", ["extension '.m'", "allowed: .yaml, .yml "]),
    "yaml into .h": ("g.h", "yaml", ["extension '.h'", "allowed: .yaml, .yml "]),
    "matlab into .h": ("g.h", "matlab", ["extension '.h'", "allowed: .m "]),
    "c-header into .m": ("g.m", "c-header", ["extension '.m'", "allowed: .h "]),
    "unknown .txt": ("g.txt", None, ["extension '.txt'", ALL_EXPORT]),
    "unknown .c": ("g.c", None, ["extension '.c'", ALL_EXPORT]),
    "unknown .json with yaml": ("g.json", "yaml", ["extension '.json'", "allowed: .yaml, .yml "]),
    "no extension": ("gains", None, ["no extension", ALL_EXPORT]),
    "unknown format": ("g.yaml", "json", ["--format 'json'", "allowed: yaml, matlab, c-header"]),
}


@pytest.mark.parametrize("case", list(EXPORT_FORMATS))
def test_export_the_extension_decides_the_format_or_is_refused(case, tmp_path):
    name, fmt, expect = EXPORT_FORMATS[case]
    out = tmp_path / name
    r = invoke(["export", TINY_STEP, "-o", out, "--force"] + (["--format", fmt] if fmt else []))
    if isinstance(expect, str):
        assert r.exit_code == 0, r.output
        assert f"({expect})" in r.output
        assert out.read_text().startswith(EXPORT_MARKS[expect])
        return
    line = assert_refused(r, *expect)
    assert fmt == "json" or line.startswith(f"ehfls-tune: error: -o {str(out)!r}: ")
    assert list(tmp_path.iterdir()) == []  # nothing written, no temp file


def test_export_to_a_device_writes_through_in_the_given_format():
    for fmt, shown in ((None, "yaml"), ("c-header", "c-header")):
        r = invoke(["export", TINY_STEP, "-o", "/dev/null"] + (["--format", fmt] if fmt else []))
        assert r.exit_code == 0 and f"/dev/null ({shown})" in r.output, r.output


def test_api_export_the_extension_decides_the_format(tmp_path):
    from ehfls_tune.api import open_results
    from ehfls_tune.rig.export import ExportError

    r = open_results(TINY_STEP)
    r.export(None, tmp_path / "g.h")
    assert (tmp_path / "g.h").read_text().startswith(EXPORT_MARKS["c-header"])
    with pytest.raises(
        ExportError, match=r"^path '.*g\.yaml': extension '\.yaml' not allowed; allowed: \.m .*fmt matlab"
    ):
        r.export(None, tmp_path / "g.yaml", fmt="matlab")
    with pytest.raises(ExportError, match=r"no extension"):
        r.export(None, tmp_path / "gains")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.h"]


def test_paper_comparison_refuses_foreign_files_and_needs_force_for_its_own(world, tmp_path):
    d = tmp_path / "pc"
    d.mkdir()
    (d / "table.csv").write_text(NOTES)
    before = snapshot(d)
    for force in ([], ["--force"]):
        assert_refused(invoke(["paper-comparison", "-o", d, *force]), "table.csv", "not a")
        assert snapshot(d) == before
    committed = tmp_path / "paper_gains"  # a copy of the committed folder: its own files
    shutil.copytree(ROOT / "results" / "paper_gains", committed)
    before = snapshot(committed)
    assert_refused(invoke(["paper-comparison", "-o", committed]), "--force")
    assert snapshot(committed) == before


# ------------------------------------------------------------------ the function itself


def test_guard_output_devices_pass_and_messages_name_the_option(tmp_path):
    assert guard_output("/dev/null", "--trace", own=lambda p: False, extensions=("csv",)) == Path("/dev/null")
    (tmp_path / "x.csv").write_text(NOTES)
    with pytest.raises(OutputError, match=r"^--trace .*x\.csv.* not replaced \(also not with --force\)"):
        guard_output(tmp_path / "x.csv", "--trace", own=lambda p: False, force=True)
    with pytest.raises(OutputError, match="is the log of this command"):
        guard_output(
            tmp_path / "x.csv",
            "--plot",
            own=lambda p: True,
            force=True,
            inputs=[("the log", tmp_path / "x.csv")],
        )
    assert guard_output(tmp_path / "x.csv", "--trace", own=lambda p: True, force=True) == tmp_path / "x.csv"


def test_trace_and_plot_on_one_path_refused(world, tmp_path):
    args = [str(a).replace("{W}", str(world)) for a in SIM]
    r = invoke(args + ["--trace", tmp_path / "x.csv", "--plot", tmp_path / "x.csv"])
    assert_refused(r, "--plot", "x.csv", "allowed: .png, .pdf, .svg")
    assert not (tmp_path / "x.csv").exists()


KINDS = {
    "plant file": own_text("plant file"),
    "trace": own_text("trace"),
    "report": own_text("report"),
    "generated code": own_text("generated code"),
    "figure": is_own_figure,
}


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    content=st.binary(max_size=300),
    kind=st.sampled_from(list(KINDS)),
    ext=st.sampled_from(["yaml", "csv", "html", "c", "png", "pdf", "svg"]),
    force=st.booleans(),
)
def test_fuzz_no_content_without_the_marker_is_replaced(tmp_path, content, kind, ext, force):
    """Whatever an existing file holds, without the toolkit's marker it is never replaced."""
    assume(not any(m.encode() in content for ms in TEXT_MARKERS.values() for m in ms))
    assume(FIGURE_MARK.encode() not in content)
    p = tmp_path / f"f.{ext}"
    p.write_bytes(content)
    with pytest.raises(OutputError, match=r"not replaced \(also not with --force\)"):
        guard_output(p, "--out", own=KINDS[kind], what=kind, force=force)
    assert p.read_bytes() == content


# ------------------------------------------------------------------ run into a folder without results


@pytest.mark.parametrize("name", ["summary.md", "best.yaml", "convergence.png"])
def test_run_never_replaces_foreign_files_in_a_folder_without_results(tmp_path, name):
    study = tmp_path / "tiny_step.yaml"
    shutil.copy(ROOT / "tests" / "data" / "studies" / "tiny_step.yaml", study)
    folder = tmp_path / "res" / "tiny_step"
    folder.mkdir(parents=True)
    (folder / name).write_text(NOTES)
    before = snapshot(tmp_path)
    r = invoke(["run", study, "--results-dir", tmp_path / "res", "--quiet", "--n-trials", "2"])
    assert_refused(r, name, "no study results", "--overwrite")
    assert snapshot(tmp_path) == before and sorted(p.name for p in folder.iterdir()) == [name]


def test_paper_comparison_writes_a_new_folder_and_replaces_it_with_force(tmp_path):
    d = tmp_path / "pc"
    r = invoke(["paper-comparison", "-o", d, "--n-sub", "2"])
    assert r.exit_code == 0, r.output
    assert all(is_own_figure(d / f"traces_{x}.png") for x in ("step", "random"))
    before = snapshot(d)
    assert_refused(invoke(["paper-comparison", "-o", d, "--n-sub", "2"]), "--force")
    assert snapshot(d) == before
    r = invoke(["paper-comparison", "-o", d, "--n-sub", "2", "--force"])
    assert r.exit_code == 0, r.output


# ------------------------------------------------------------------ a comparison study's root files

COMPARISON = """name: cmp
margins: none
controllers:
  pi: {tune: [kp, ki]}
scenarios: [{disturbance: step}]
duration_s: 0.3
objectives: [{metric: rmse}]
optimizer: {n_trials: 4, batch_size: 4}
"""
TRACE = "traces_sine_step_ideal.png"  # the one trace figure this comparison writes
#: a PNG without the toolkit's figure mark (a comparison figure committed before the mark existed)
UNMARKED_PNG = ROOT / "tests" / "data" / "unmarked_figure.png"


@pytest.fixture(scope="module")
def own_comparison(tmp_path_factory):
    """The root of a comparison that ``run`` wrote (comparison.csv, comparison.md, a trace, pi/)."""
    w = tmp_path_factory.mktemp("comparison")
    (w / "cmp.yaml").write_text(COMPARISON)
    r = invoke(["run", w / "cmp.yaml", "--results-dir", w / "res", "--quiet"])
    assert r.exit_code == 0, r.output
    root = w / "res" / "cmp"
    assert {"comparison.csv", "comparison.md", TRACE, "pi"} <= {p.name for p in root.iterdir()}
    assert is_own_figure(root / TRACE)
    return root


def _put(root: Path, name: str, content=NOTES) -> None:
    p = root / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_bytes(content if isinstance(content, bytes) else content.encode())


#: case → (start from run's own root?, what is put there, needles of the refusal,
#:         whether --overwrite then replaces it: the single-study semantics)
COMPARISON_ROOTS = {
    "foreign comparison.md, no results": (
        False,
        lambda root: _put(root, "comparison.md"),
        ["comparison.md", "no comparison results", "--overwrite"],
        True,
    ),
    "foreign comparison.csv, no results": (
        False,
        lambda root: _put(root, "comparison.csv"),
        ["comparison.csv", "not a comparison table written by ehfls_tune", "--overwrite"],
        True,
    ),
    "foreign trace figure, no results": (
        False,
        lambda root: _put(root, TRACE),
        [TRACE, "no comparison results"],
        True,
    ),
    "a single study's results folder": (
        False,
        lambda root: shutil.copytree(ROOT / "results" / "quickstart", root, dirs_exist_ok=True),
        ["single-controller study", "study.json", "--overwrite"],
        True,
    ),
    "foreign comparison.md over run's own": (
        True,
        lambda root: _put(root, "comparison.md"),
        ["comparison.md", "not a comparison summary written by ehfls_tune"],
        True,
    ),
    "foreign comparison.csv over run's own": (
        True,
        lambda root: _put(root, "comparison.csv", "a,b\n1,2\n"),
        ["comparison.csv", "not a comparison table"],
        True,
    ),
    "foreign trace figure over run's own": (
        True,
        lambda root: _put(root, TRACE),
        [TRACE, "not a figure written by ehfls_tune"],
        True,
    ),
    "another comparison's controller folder": (
        True,
        lambda root: shutil.copytree(root / "pi", root / "abc"),
        ["controller(s) abc", "does not tune"],
        True,
    ),
    "comparison.csv listing another controller": (
        True,
        lambda root: _put(
            root, "comparison.csv", (root / "comparison.csv").read_text().replace("\npi,", "\nabc,")
        ),
        ["controller(s) abc", "does not tune"],
        True,
    ),
    "comparison.csv a FIFO": (
        True,
        lambda root: ((root / "comparison.csv").unlink(), os.mkfifo(root / "comparison.csv")),
        ["comparison.csv", "not a regular file"],
        False,
    ),
}


@pytest.mark.parametrize("case", list(COMPARISON_ROOTS))
def test_a_comparison_never_replaces_root_files_it_did_not_write(own_comparison, tmp_path, case):
    from_own, put, needles, overwrite_replaces = COMPARISON_ROOTS[case]
    (tmp_path / "cmp.yaml").write_text(COMPARISON)
    root = tmp_path / "res" / "cmp"
    if from_own:
        shutil.copytree(own_comparison, root)
    else:
        root.mkdir(parents=True)
    put(root)
    before, names = snapshot(tmp_path), sorted(p.name for p in root.iterdir())
    args = ["run", tmp_path / "cmp.yaml", "--results-dir", tmp_path / "res", "--quiet", "--n-trials", "6"]
    assert_refused(invoke(args), str(root), *needles)
    assert snapshot(tmp_path) == before and sorted(p.name for p in root.iterdir()) == names
    r = invoke(args + ["--overwrite"])
    if not overwrite_replaces:
        assert_refused(r, *needles)
        assert snapshot(tmp_path) == before
        return
    assert r.exit_code == 0, r.output
    assert (root / "comparison.md").read_text().startswith("# cmp: controllers tuned on the same scenarios")
    assert (root / "comparison.csv").read_text().startswith("controller,gains,scenario,")
    assert is_own_figure(root / TRACE)


def test_a_comparison_replaces_its_own_root_files(own_comparison, tmp_path):
    """run's own root (also with trace figures older than the figure mark, as committed) is
    continued: more trials rewrite comparison.csv / .md and the trace; the same budget
    leaves every file as it is."""
    (tmp_path / "cmp.yaml").write_text(COMPARISON)
    root = tmp_path / "res" / "cmp"
    shutil.copytree(own_comparison, root)
    shutil.copy(UNMARKED_PNG, root / TRACE)
    assert not is_own_figure(root / TRACE)
    args = ["run", tmp_path / "cmp.yaml", "--results-dir", tmp_path / "res", "--quiet"]
    files = lambda: {p: h for p, h in snapshot(tmp_path).items() if not p.name.startswith("study.db")}  # noqa: E731
    before = files()
    r = invoke(args)
    assert r.exit_code == 0 and "0 new trials" in r.output, r.output
    assert files() == before  # the storage holds the writer claim; every result file stands
    r = invoke(args + ["--n-trials", "6"])
    assert r.exit_code == 0, r.output
    assert is_own_figure(root / TRACE)
    assert len(pd.read_csv(root / "pi" / "trials.csv")) == 6
