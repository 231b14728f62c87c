"""Hostile input on the study / results side (issue #11), table-driven through the CLI.

Every case must end in exit status 2, one line naming the offender, no traceback, and
leave the files already stored (a results folder made once per module) byte-identical.
"""

from __future__ import annotations

import copy
import gc
import hashlib
import shutil
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.cli import main

BASE = {
    "name": "hb",
    "controller": "pi",
    "tune": ["kp", "ki"],
    "scenarios": [{"reference": "sine"}],
    "duration_s": 0.05,
    "objectives": [{"metric": "rmse"}],
    "optimizer": {"sampler": "random", "n_trials": 4, "batch_size": 2, "seed": 0},
}


def snapshot(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """A study file and its results folder (4 trials), made once."""
    root = tmp_path_factory.mktemp("bad_input")
    (root / "studies").mkdir()
    study = root / "studies" / "hb.yaml"
    study.write_text(yaml.safe_dump(BASE))
    r = CliRunner().invoke(main, ["run", str(study), "--results-dir", str(root / "res"), "--quiet"])
    assert r.exit_code == 0, r.output
    gc.collect()  # close the run's SQLite connection now (WAL checkpoint), not inside a later case
    return root


def doc(**changes) -> dict:
    d = copy.deepcopy(BASE)
    for k, v in changes.items():
        node, *path = k.split(".")
        if path:
            d.setdefault(node, {})[path[0]] = v
        else:
            d[node] = v
    return d


# (id, study document or raw text/bytes, extra args, text the message must contain)
STUDY_CASES = [
    ("name-dotdot", doc(name=".."), [], "name '..'"),
    ("name-slash", doc(name="../../x"), [], "name"),
    ("n_trials-true", doc(**{"optimizer.n_trials": True}), [], "n_trials"),
    ("fixed-true", doc(tune=["kp"], fixed={"ki": True}), [], "fixed.ki"),
    ("high-inf", doc(tune={"kp": {"high": float("inf")}, "ki": None}), [], "tune.kp.high=inf"),
    ("max-nan", doc(constraints=[{"type": "rmse", "max": float("nan")}]), [], "constraints.0.max=nan"),
    (
        "seed-1e23",
        "name: hb\ncontroller: pi\ntune: [kp, ki]\nscenarios: [{reference: sine}]\n"
        "objectives: [{metric: rmse}]\noptimizer: {seed: 1.0e+23}\n",
        [],
        "optimizer.seed",
    ),
    ("seed-huge-int", doc(**{"optimizer.seed": 10**23}), [], "optimizer.seed"),
    ("max-on-sampled-data", doc(constraints=[{"type": "sampled_data", "max": 1}]), [], "sampled_data"),
    ("min-on-rmse", doc(constraints=[{"type": "rmse", "max": 1, "min": 0}]), [], "rmse"),
    ("duplicate-key", "name: hb\nname: hc\ncontroller: pi\n", [], "duplicate key 'name'"),
    ("two-identical-objectives", doc(objectives=[{"metric": "rmse"}, {"metric": "rmse"}]), [], "rmse_mean"),
    ("binary-study-file", b"\x00\x01\x02\xff\xfe", [], "binary"),
    ("not-utf8-study-file", b"name: \xff\xfe\n", [], "UTF-8"),
    ("empty-study-file", "", [], "mapping"),
    ("alias-bomb", "a: &a [x, x]\nb: *a\n", [], "anchors"),
    (
        "reference-file-escapes",
        doc(scenarios=[{"reference": "file", "reference_file": "../../../etc/hostname"}]),
        [],
        "leaves the study file's folder",
    ),
    ("study-name-dotdot", BASE, ["--study-name", ".."], "'..'"),
    ("study-name-escape", BASE, ["--study-name", "../../x"], "'../../x'"),
    ("study-name-empty", BASE, ["--study-name", ""], "''"),
    ("study-name-nul", BASE, ["--study-name", "a\x00b"], "not allowed"),
    ("storage-empty", BASE, ["--storage", ""], "--storage ''"),
    ("storage-garbage", BASE, ["--storage", "garbage"], "'garbage'"),
    ("storage-foo", BASE, ["--storage", "foo://"], "'foo'"),
    ("storage-mysql", BASE, ["--storage", "mysql://u@localhost/db"], "'mysql'"),
    ("storage-missing-folder", BASE, ["--storage", "sqlite:////nonexistent/dir/x.db"], "/nonexistent/dir"),
    (
        "memory-3600s-64-plants",  # issue 21: died of ArrayMemoryError; now refused before allocating
        doc(duration_s=3600, scenarios=[{"reference": "sine", "uncertainty": {"n_plants": 64}}]),
        [],
        "allowed: at most 4 GB",
    ),
    (
        "memory-batch",
        doc(**{"optimizer.batch_size": 65536}, scenarios=[{"uncertainty": {"n_plants": 4096}}]),
        [],
        "batch_size 65536",
    ),
    ("plant-missing", doc(plant="nope.yaml"), [], "plant file"),
    ("study-file-is-a-folder", None, [], "is a folder"),
]


def _write_study(folder: Path, content) -> Path:
    p = folder / "case.yaml"
    if content is None:
        p.mkdir()
    elif isinstance(content, bytes):
        p.write_bytes(content)
    elif isinstance(content, str):
        p.write_text(content)
    else:
        p.write_text(yaml.safe_dump(content))
    return p


def assert_one_line_refusal(r, needle: str) -> str:
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert r.exit_code == 2, r.output
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert len(lines) == 1, r.output
    assert "Traceback" not in r.output
    assert needle in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("command", ["run", "worker"])
@pytest.mark.parametrize("case", STUDY_CASES, ids=[c[0] for c in STUDY_CASES])
def test_bad_study_input_is_one_line_exit_2_and_stored_files_stay(world, case, command, tmp_path):
    name, content, args, needle = case
    if command == "worker" and "--storage" not in args:
        args = args + ["--storage", f"sqlite:///{tmp_path / 'w.db'}"]
    studies = world / "studies"
    p = _write_study(studies, content)
    before = snapshot(world / "res")
    try:
        r = CliRunner().invoke(
            main,
            [command, str(p), "--results-dir", str(world / "res"), "--quiet", *args]
            if command == "run"
            else [command, str(p), "--quiet", *args],
        )
        line = assert_one_line_refusal(r, needle)
        assert line.count("case.yaml") <= 1, line  # the study path once (issue 21)
        if name == "reference-file-escapes":
            host = Path("/etc/hostname")
            if host.is_file() and host.read_text().strip():
                assert host.read_text().strip() not in line  # no foreign file contents
    finally:
        p.rmdir() if p.is_dir() else p.unlink()
    assert snapshot(world / "res") == before
    assert not (world.parent / "x").exists() and not (world / "x").exists()


# ----------------------------------------------------------------- damaged results folders


def _damage(folder: Path, which: str) -> None:
    if which == "trials-empty":
        (folder / "trials.csv").write_text("")
    elif which == "trials-binary":
        (folder / "trials.csv").write_bytes(b"\x00\xff" * 100)
    elif which == "trials-garbage":
        (folder / "trials.csv").write_text('no,such\n"unclosed\n')
    elif which == "trials-not-utf8":
        (folder / "trials.csv").write_bytes(b"number,state\n\xff\xfe,\n")
    elif which == "trials-text-in-gain":
        text = (folder / "trials.csv").read_text().splitlines()
        head = text[0].split(",")
        row = text[1].split(",")
        row[head.index("kp")] = "oops"
        (folder / "trials.csv").write_text("\n".join([text[0], ",".join(row), *text[2:]]) + "\n")
    elif which == "json-empty":
        (folder / "study.json").write_text("")
    elif which == "json-binary":
        (folder / "study.json").write_bytes(b"\x00\x01")
    elif which == "json-garbage":
        (folder / "study.json").write_text("{not json")
    elif which == "json-list":
        (folder / "study.json").write_text("[1, 2]")
    elif which == "json-bad-spec":
        (folder / "study.json").write_text('{"spec": {"name": "x"}}')


DAMAGE = [
    "trials-empty",
    "trials-binary",
    "trials-garbage",
    "trials-not-utf8",
    "trials-text-in-gain",
    "json-empty",
    "json-binary",
    "json-garbage",
    "json-list",
    "json-bad-spec",
]


@pytest.mark.parametrize("command", ["show", "export", "report"])
@pytest.mark.parametrize("damage", DAMAGE)
def test_damaged_results_folder_is_one_line_exit_2(world, damage, command, tmp_path):
    folder = tmp_path / "hb"
    shutil.copytree(world / "res" / "hb", folder)
    _damage(folder, damage)
    before = snapshot(folder)
    args = {
        "show": ["show", str(folder)],
        "export": ["export", str(folder), "-o", str(tmp_path / "g.yaml"), "--force"],
        "report": ["report", str(folder), "-o", str(tmp_path / "r.html")],
    }[command]
    r = CliRunner().invoke(main, args)
    needle = "trials.csv" if damage.startswith("trials") else "study.json"
    assert_one_line_refusal(r, needle)
    assert snapshot(folder) == before
    assert not (tmp_path / "g.yaml").exists() and not (tmp_path / "r.html").exists()


# ----------------------------------------------------------------- export never replaces a study's files


@pytest.mark.parametrize(
    "target", ["trials.csv", "study.json", "summary.md", "best.yaml", "convergence.png", "study.db"]
)
@pytest.mark.parametrize("force", [False, True])
def test_export_onto_the_studys_own_files_is_refused(world, target, force):
    folder = world / "res" / "hb"
    before = snapshot(world / "res")
    r = CliRunner().invoke(
        main, ["export", str(folder), "-o", str(folder / target)] + (["--force"] if force else [])
    )
    assert_one_line_refusal(r, target)
    assert snapshot(world / "res") == before


def test_export_replaces_only_a_previous_export(world, tmp_path):
    folder = world / "res" / "hb"
    other = tmp_path / "notes.yaml"
    other.write_text("my notes\n")
    r = CliRunner().invoke(main, ["export", str(folder), "-o", str(other), "--force"])
    assert_one_line_refusal(r, "not a gain file written by export")
    assert other.read_text() == "my notes\n"
    out = tmp_path / "g.yaml"
    for fmt in ("yaml", "matlab", "c-header", "yaml"):  # each replaces the previous export
        r = CliRunner().invoke(main, ["export", str(folder), "-o", str(out), "--force", "--format", fmt])
        assert r.exit_code == 0, r.output
    assert out.read_text().startswith("# ehfls_tune rig gain file")


# ----------------------------------------------------------------- report / export on unusable folders (issue 21)

TINY_COMPARE = Path(__file__).resolve().parent / "data" / "results" / "tiny_compare"


def _damage_comparison(csv: Path, how: str) -> None:
    text = csv.read_text()
    lines = text.splitlines()
    if how == "truncated-mid-row":
        csv.write_text(text[: len(lines[0]) + 60])
    elif how == "rows-of-a-controller-cut":
        csv.write_text("\n".join(lines[:5]) + "\n")  # pi only: abc and rasmc folders remain
    elif how == "binary":
        csv.write_bytes(b"garbage\x00\x01")
    elif how == "empty":
        csv.write_text("")
    elif how == "header-only":
        csv.write_text(lines[0] + "\n")
    elif how == "column-missing":
        csv.write_text("\n".join(",".join(x.split(",")[:-1]) for x in lines) + "\n")
    elif how == "text-in-rmse":
        head = lines[0].split(",")
        row = lines[1].split(",")
        row[head.index("rmse_N")] = "fast"
        csv.write_text("\n".join([lines[0], ",".join(row), *lines[2:]]) + "\n")
    elif how == "diverged-not-bool":
        csv.write_text(text.replace(",False\n", ",maybe\n", 1))


COMPARISON_DAMAGE = [
    "truncated-mid-row",
    "rows-of-a-controller-cut",
    "binary",
    "empty",
    "header-only",
    "column-missing",
    "text-in-rmse",
    "diverged-not-bool",
]


@pytest.mark.parametrize("damage", COMPARISON_DAMAGE)
def test_report_on_a_damaged_comparison_csv_is_one_line_exit_2(damage, tmp_path):
    folder = tmp_path / "cmp"
    shutil.copytree(TINY_COMPARE, folder)
    _damage_comparison(folder / "comparison.csv", damage)
    before = snapshot(folder)
    r = CliRunner().invoke(main, ["report", str(folder), "-o", str(tmp_path / "r.html")])
    assert_one_line_refusal(r, "comparison.csv")
    assert snapshot(folder) == before and not (tmp_path / "r.html").exists()


def test_report_on_a_header_only_trials_csv_is_one_line_exit_2(world, tmp_path):
    folder = tmp_path / "hb"
    shutil.copytree(world / "res" / "hb", folder)
    trials = folder / "trials.csv"
    trials.write_text(trials.read_text().splitlines()[0] + "\n")
    r = CliRunner().invoke(main, ["report", str(folder), "-o", str(tmp_path / "r.html")])
    assert_one_line_refusal(r, "no complete trial")
    assert not (tmp_path / "r.html").exists()


def test_export_and_report_after_the_plant_file_moved_are_one_line(tmp_path):
    plant = Path(__file__).resolve().parents[1] / "studies" / "calibration" / "true_plant.yaml"
    shutil.copy(plant, tmp_path / "plant.yaml")
    study = tmp_path / "pl.yaml"
    study.write_text(yaml.safe_dump(doc(name="pl", plant="plant.yaml")))
    res = tmp_path / "res"
    r = CliRunner().invoke(main, ["run", str(study), "--results-dir", str(res), "--quiet"])
    assert r.exit_code == 0, r.output
    (tmp_path / "plant.yaml").rename(tmp_path / "moved.yaml")
    before = snapshot(res)
    for args in (["export", str(res / "pl"), "-o", str(tmp_path / "g.yaml")], ["report", str(res / "pl")]):
        r = CliRunner().invoke(main, args)
        line = assert_one_line_refusal(r, "plant.yaml")
        assert line.count(str(res / "pl")) == 1, line
    assert snapshot(res) == before and not (tmp_path / "g.yaml").exists()
