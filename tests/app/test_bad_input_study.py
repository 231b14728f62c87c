"""Hostile input on the study / results side (issue #11), table-driven through the CLI.

Every case must end in exit status 2, one line naming the offender, no traceback, and
leave the files already stored (a results folder made once per module) byte-identical.
"""

from __future__ import annotations

import copy
import gc
import hashlib
import shutil
import tempfile
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ehfls_tune.cli import main

BASE = {
    "name": "hb",
    "margins": "none",  # tiny budgets: no default margin requirements (tests/stability/test_margins.py)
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
    (  # Python's int-string limit: was PyYAML's bare ValueError
        "integer-of-5000-digits",
        "name: hb\ncontroller: pi\ntune: [kp, ki]\nscenarios: [{reference: sine}]\n"
        "objectives: [{metric: rmse}]\noptimizer: {seed: " + "9" * 5000 + "}\n",
        [],
        "integer of 5000 digits is out of range (at most 4300 digits allowed)",
    ),
    (  # a date out of range (month 13): was datetime's bare ValueError, a traceback
        "date-out-of-range",
        "name: hb\ncontroller: pi\ntune: [kp, ki]\nscenarios: [{reference: sine}]\n"
        "objectives: [{metric: rmse}]\noptimizer: {seed: 2020-13-45}\n",
        [],
        "(line 6, column 19): a date or time out of range (month must be in 1..12)",
    ),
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
    for name, fmt, first in (
        ("g.yaml", "yaml", "# ehfls_tune rig gain file"),
        ("g.m", "matlab", "% generated from the ehfls_tune"),
        ("g.h", "c-header", "/* generated from the ehfls_tune"),
    ):
        out = tmp_path / name
        for fmt_args in ([], ["--format", fmt]):  # each replaces the previous export of its format
            r = CliRunner().invoke(main, ["export", str(folder), "-o", str(out), "--force", *fmt_args])
            assert r.exit_code == 0, r.output
            assert f"({fmt})" in r.output
        assert out.read_text().startswith(first)
    # a previous export under another format's extension is not replaced by that format
    before = snapshot(tmp_path)
    for name, fmt in (("g.yaml", "matlab"), ("g.m", "c-header"), ("g.h", "yaml")):
        r = CliRunner().invoke(main, ["export", str(folder), "-o", str(tmp_path / name), "--format", fmt])
        line = assert_one_line_refusal(r, name)
        assert f"--format {fmt} writes" in line and "allowed: ." in line
    assert snapshot(tmp_path) == before


# ----------------------------------------------------------------- report / export on unusable folders (issue 21)

TINY_COMPARE = Path(__file__).resolve().parents[1] / "data" / "results" / "tiny_compare"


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
    assert_one_line_refusal(r, "trials.csv: holds 0 trials")
    assert not (tmp_path / "r.html").exists()


def test_export_and_report_after_the_plant_file_moved_are_one_line(tmp_path):
    plant = Path(__file__).resolve().parents[2] / "studies" / "calibration" / "true_plant.yaml"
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


# ----------------------------------------------------------------- edited evidence (issue 21, class 3)
#
# trials.csv is re-derived, never trusted: against summary.md, best.yaml and the folder's
# storage (study.db), and — without the storage — by re-simulating the chosen trial; the
# study's plant and signal files must still hold what it was scored on.

PLANT = Path(__file__).resolve().parents[2] / "studies" / "calibration" / "calibrated_plant.yaml"


@pytest.fixture(scope="module")
def evidence_world(tmp_path_factory):
    """A study on a plant file with a recorded reference signal, run once (4 trials)."""
    root = tmp_path_factory.mktemp("evidence")
    studies = root / "studies"
    studies.mkdir()
    shutil.copy(PLANT, studies / "plant.yaml")
    rows = [f"{k * 0.001:.3f},{2000.0 * (k >= 10):.1f}" for k in range(100)]
    (studies / "ref.csv").write_text("t,F_ref\n" + "\n".join(rows) + "\n")
    study = {
        **BASE,
        "name": "ev",
        "plant": "plant.yaml",
        "scenarios": [{"reference": "file", "reference_file": "ref.csv"}],
    }
    (studies / "ev.yaml").write_text(yaml.safe_dump(study))
    r = CliRunner().invoke(
        main, ["run", str(studies / "ev.yaml"), "--results-dir", str(root / "res"), "--quiet"]
    )
    assert r.exit_code == 0, r.output
    gc.collect()
    return root


def _csv_rows(folder: Path) -> tuple[list[str], list[list[str]]]:
    import csv

    with open(folder / "trials.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def _write_rows(folder: Path, head: list[str], rows: list[list[str]]) -> None:
    import csv

    with open(folder / "trials.csv", "w", newline="") as fh:
        csv.writer(fh).writerows([head, *rows])


def _best(folder: Path) -> int:
    return int(yaml.safe_load((folder / "best.yaml").read_text())["provenance"]["trial"])


def _edit_trials(folder: Path, which: str) -> None:
    head, rows = _csv_rows(folder)
    best = _best(folder)
    by_number = {int(r[0]): r for r in rows}
    obj = head.index("rmse_mean")
    if which == "best-value-edited":
        by_number[best][obj] = repr(float(by_number[best][obj]) * 0.5)
    elif which == "other-value-edited":  # another trial made to look best
        other = next(n for n in by_number if n != best)
        by_number[other][obj] = "1e-6"
        by_number[other][head.index("feasible")] = "True"
    elif which == "best-gain-edited":
        g = head.index("kp")
        by_number[best][g] = repr(float(by_number[best][g]) * 1.5)
    elif which == "truncated":
        rows = [r for r in rows if int(r[0]) == best]
    elif which == "row-missing":
        rows = [r for r in rows if int(r[0]) != best]
    _write_rows(folder, head, rows)


TRIALS_EDITS = ["best-value-edited", "other-value-edited", "best-gain-edited", "truncated", "row-missing"]


def _cmd(command: str, folder: Path, tmp_path: Path) -> list[str]:
    return {
        "show": ["show", str(folder)],
        "export": ["export", str(folder), "--best", "--force", "-o", str(tmp_path / "g.yaml")],
        "report": ["report", str(folder), "-o", str(tmp_path / "r.html")],
    }[command]


@pytest.mark.parametrize("storage", ["study.db", "no-storage"])
@pytest.mark.parametrize("command", ["show", "export", "report"])
@pytest.mark.parametrize("edit", TRIALS_EDITS)
def test_edited_trials_csv_is_refused_not_trusted(world, edit, command, storage, tmp_path):
    folder = tmp_path / "hb"
    shutil.copytree(world / "res" / "hb", folder)
    if storage == "no-storage":  # as committed results ship
        for p in folder.glob("study.db*"):
            p.unlink()
    _edit_trials(folder, edit)
    before = snapshot(folder)
    r = CliRunner().invoke(main, _cmd(command, folder, tmp_path))
    line = assert_one_line_refusal(r, "trials.csv")
    assert "not trusted" in line
    assert snapshot(folder) == before
    assert not (tmp_path / "g.yaml").exists() and not (tmp_path / "r.html").exists()


def test_edited_value_of_a_chosen_trial_is_re_simulated_without_storage(world, tmp_path):
    """No storage, no best.yaml / summary.md to compare with: export --trial N re-simulates N."""
    folder = tmp_path / "hb"
    shutil.copytree(world / "res" / "hb", folder)
    for name in ("study.db", "best.yaml", "summary.md"):
        (folder / name).unlink()
    head, rows = _csv_rows(folder)
    n = int(rows[1][0])
    rows[1][head.index("rmse_mean")] = repr(float(rows[1][head.index("rmse_mean")]) * 1.001)
    _write_rows(folder, head, rows)
    before = snapshot(folder)
    out = tmp_path / "g.yaml"
    r = CliRunner().invoke(main, ["export", str(folder), "--trial", str(n), "--force", "-o", str(out)])
    line = assert_one_line_refusal(r, f"trial {n} column rmse_mean")
    assert "does not reproduce" in line and "re-simulated" in line
    assert snapshot(folder) == before and not out.exists()
    # the untouched trials still export (re-simulated, they reproduce)
    other = int(rows[0][0])
    r = CliRunner().invoke(main, ["export", str(folder), "--trial", str(other), "--force", "-o", str(out)])
    assert r.exit_code == 0, r.output


def _copy_evidence_world(src: Path, root: Path) -> Path:
    """A copy of the evidence study; study.json names its plant file by absolute path (it
    enters the problem hash by content), so the copy is pointed at the copied plant file."""
    import json

    shutil.copytree(src / "studies", root / "studies")
    shutil.copytree(src / "res", root / "res")
    meta_p = root / "res" / "ev" / "study.json"
    meta = json.loads(meta_p.read_text())
    meta["spec"]["plant"] = str(root / "studies" / "plant.yaml")
    meta_p.write_text(json.dumps(meta, indent=1))
    return root / "res" / "ev"


def _edit_inputs(root: Path, which: str) -> str:
    studies = root / "studies"
    if which == "plant-edited":
        p = studies / "plant.yaml"
        p.write_text(p.read_text() + "# edited after the study\n")
        return "plant"
    if which == "plant-edited-unrecorded":  # study.json before plant_sha256: the problem hash tells
        import json

        meta_p = root / "res" / "ev" / "study.json"
        meta = json.loads(meta_p.read_text())
        del meta["plant_sha256"]
        meta_p.write_text(json.dumps(meta, indent=1))
        p = studies / "plant.yaml"
        p.write_text(p.read_text().replace("value: 0.00038\n", "value: 0.00045\n", 1))
        return "plant file"
    if which == "plant-moved":
        (studies / "plant.yaml").rename(studies / "plant_moved.yaml")
        return "missing"
    if which == "signal-edited":
        p = studies / "ref.csv"
        p.write_text(p.read_text().replace("2000.0", "2500.0"))
        return "reference_file"
    if which == "signal-moved":
        (studies / "ref.csv").unlink()
        return "missing"
    raise AssertionError(which)


INPUT_EDITS = ["plant-edited", "plant-edited-unrecorded", "plant-moved", "signal-edited", "signal-moved"]


@pytest.mark.parametrize("command", ["show", "export", "report"])
@pytest.mark.parametrize("edit", INPUT_EDITS)
def test_study_inputs_changed_after_the_study_are_refused(evidence_world, edit, command, tmp_path):
    root = tmp_path / "w"
    folder = _copy_evidence_world(evidence_world, root)
    r = CliRunner().invoke(main, _cmd(command, folder, tmp_path))  # before the edit: fine
    assert r.exit_code == 0, r.output
    (tmp_path / "g.yaml").unlink(missing_ok=True)
    (tmp_path / "r.html").unlink(missing_ok=True)
    needle = _edit_inputs(root, edit)
    before = snapshot(root)
    r = CliRunner().invoke(main, _cmd(command, folder, tmp_path))
    line = assert_one_line_refusal(r, "study.json")
    assert needle in line
    assert snapshot(root) == before
    assert not (tmp_path / "g.yaml").exists() and not (tmp_path / "r.html").exists()


@pytest.mark.parametrize("edit", ["plant-edited", "plant-moved", "signal-edited", "signal-moved"])
def test_check_of_a_gain_file_refuses_a_changed_or_moved_plant_file(evidence_world, edit, tmp_path):
    """The plant file named by the provenance is re-checked (exit 2); a recorded signal file is
    re-read: moved → exit 2 one line, edited → the re-simulation drifts (exit 1)."""
    root = tmp_path / "w"
    folder = _copy_evidence_world(evidence_world, root)
    g = tmp_path / "g.yaml"
    r = CliRunner().invoke(main, ["export", str(folder), "-o", str(g), "--force"])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(main, ["check", str(g)])
    assert r.exit_code in (0, 1) and "reproduce" in r.output, r.output
    _edit_inputs(root, edit)
    before = snapshot(tmp_path)
    r = CliRunner().invoke(main, ["check", str(g)])
    if edit == "signal-edited":
        assert r.exit_code == 1 and "recorded objective values: DRIFT" in r.output, r.output
    elif edit == "signal-moved":
        assert_one_line_refusal(r, "ref.csv")
    else:
        line = assert_one_line_refusal(r, "provenance.nominal_model_origin.plant_file")
        assert ("changed" if edit == "plant-edited" else "missing") in line
    assert snapshot(tmp_path) == before


RESULTS = Path(__file__).resolve().parents[2] / "results"


def test_committed_results_still_export_and_check(tmp_path):
    """Happy path on copies of committed results (no study.db: the chosen trial is
    re-simulated and reproduces; summary.md, best.yaml and pareto.csv agree)."""
    committed = snapshot(RESULTS / "quickstart")
    folder = tmp_path / "quickstart"
    shutil.copytree(RESULTS / "quickstart", folder)
    before = snapshot(folder)
    g = tmp_path / "g.yaml"
    r = CliRunner().invoke(main, ["export", str(folder), "--best", "-o", str(g)])
    assert r.exit_code == 0, r.output
    assert f"trial {_best(folder)} of quickstart" in r.output
    r = CliRunner().invoke(main, ["check", str(g)])
    # tuned on the rig loop with the default margin requirements (issue 20): all hold
    assert r.exit_code == 0, r.output
    assert "recorded objective values: reproduce" in r.output and "certificates: hold" in r.output
    assert "margin requirements" in r.output and "NOT met" not in r.output
    pareto = tmp_path / "rasmc_pareto"
    shutil.copytree(RESULTS / "rasmc_pareto", pareto)
    r = CliRunner().invoke(main, ["show", str(pareto)])
    assert r.exit_code == 0, r.output
    assert snapshot(folder) == before and snapshot(RESULTS / "quickstart") == committed


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzz_any_edited_value_of_an_exported_trial_is_refused(world, data):
    """Any one number of the exported trial's row (gain, objective, constraint, per-scenario
    metric) edited in trials.csv: with the storage beside it or without (re-simulated), export
    refuses it in one line and changes nothing."""
    src = world / "res" / "hb"
    head, rows = _csv_rows(src)
    i = data.draw(st.integers(0, len(rows) - 1), label="row")
    cols = [c for c in head if c in ("kp", "ki", "rmse_mean") or c.startswith("g_") or "@" in c]
    col = data.draw(st.sampled_from(cols), label="column")
    low = 1e-2 if col in ("kp", "ki") else 1e-4  # a gain moved far enough to change the metrics
    delta = data.draw(st.floats(low, 0.5), label="delta") * data.draw(st.sampled_from([-1, 1]))
    storage = data.draw(st.booleans(), label="storage")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "hb"
        shutil.copytree(src, folder)
        if not storage:
            for p in folder.glob("study.db*"):
                p.unlink()
        j = head.index(col)
        v = float(rows[i][j])
        rows = [list(r) for r in rows]
        rows[i][j] = repr(v + delta * max(abs(v), 1.0) if col not in ("kp", "ki") else v * (1 + delta))
        _write_rows(folder, head, rows)
        before = snapshot(folder)
        out = Path(tmp) / "g.yaml"
        r = CliRunner().invoke(
            main, ["export", str(folder), "--trial", rows[i][0], "--force", "-o", str(out)]
        )
        line = assert_one_line_refusal(r, "trials.csv")
        assert "not trusted" in line
        assert snapshot(folder) == before and not out.exists()


@pytest.mark.parametrize("edit", ["best-value-edited", "truncated", "other-value-edited"])
def test_run_does_not_import_an_edited_trials_csv_into_a_new_storage(world, edit, tmp_path):
    """Committed results (no study.db) are resumed by rebuilding the storage from trials.csv:
    an edited or truncated table is refused before anything is created."""
    shutil.copytree(world / "studies", tmp_path / "studies")
    shutil.copytree(world / "res", tmp_path / "res")
    folder = tmp_path / "res" / "hb"
    for p in folder.glob("study.db*"):
        p.unlink()
    _edit_trials(folder, edit)
    before = snapshot(tmp_path)
    args = ["run", str(tmp_path / "studies" / "hb.yaml"), "--results-dir", str(tmp_path / "res"), "--quiet"]
    r = CliRunner().invoke(main, [*args, "--n-trials", "6"])
    line = assert_one_line_refusal(r, "trials.csv")
    assert "nothing imported" in line
    assert snapshot(tmp_path) == before and not list(folder.glob("study.db*"))


@pytest.mark.parametrize("command", ["show", "export", "report"])
def test_edited_best_yaml_is_refused(world, command, tmp_path):
    """best.yaml vouches for trials.csv only when its checksum holds."""
    folder = tmp_path / "hb"
    shutil.copytree(world / "res" / "hb", folder)
    p = folder / "best.yaml"
    p.write_text(p.read_text().replace("Do not edit by hand", "Do not edit by foot", 1))
    before = snapshot(folder)
    r = CliRunner().invoke(main, _cmd(command, folder, tmp_path))
    assert "checksum" in assert_one_line_refusal(r, "best.yaml")
    assert snapshot(folder) == before
