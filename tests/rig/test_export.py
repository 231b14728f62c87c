"""Rig export: round trips, formats, checksum, refusals, check with drift detection."""

import json
import re

import optuna
import pytest
import yaml
from click.testing import CliRunner

from ehfls_tune.app.run import run_study
from ehfls_tune.cli import main
from ehfls_tune.rig.export import ExportError, check_file, export
from ehfls_tune.rig.gainfile import SCHEMA_FILE, GainFileError, json_schema, load_gain_file

STUDY = {
    "name": "exp",
    "margins": "none",  # export mechanics: the tiny budget meets no default margin requirement
    "controller": "rasmc",
    "tune": {"h": {"low": 5, "high": 50}, "c1": {"low": 200, "high": 400}},
    "fixed": {
        "beta": 1.0,
        "c2": 300.0,
        "k1_bar": 300.0,
        "k2_bar": 300.0,
        "eps1": 0.0,
        "eps2": 0.0,
        "eps3": 0.0,
    },
    "scenarios": [{"disturbance": "step"}, {"disturbance": "random", "reference": "multisine"}],
    "duration_s": 0.5,
    "objectives": [{"metric": "rmse"}, {"metric": "chattering_energy", "aggregate": "worst"}],
    # the rmse bound splits the six seeded trials (RMSE 155..222 N): feasible and infeasible ones
    "constraints": [
        {"type": "saturation_fraction", "max": 0.05},
        {"type": "q_margin", "min": 0},
        {"type": "rmse", "max": 190.0},
    ],
    "optimizer": {"sampler": "random", "n_trials": 6, "batch_size": 6, "seed": 2},
}


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    d = tmp_path_factory.mktemp("exp")
    (d / "s.yaml").write_text(yaml.safe_dump(STUDY))
    r = run_study(d / "s.yaml", results_root=d / "res", progress=False)
    return r


def test_round_trip_gains_bit_identical(results, tmp_path):
    out = tmp_path / "g.yaml"
    doc = export(results.results_dir, out, knee=True)
    loaded = load_gain_file(out)
    assert loaded.gains == {k: q["value"] for k, q in doc["gains"].items()}
    study = optuna.load_study(study_name="exp", storage=results.storage)
    params = study.trials[doc["provenance"]["trial"]].params
    for name, value in params.items():
        assert loaded.gains[name] == value  # bit-identical to what the sampler proposed
    assert loaded.doc.certificates.violations == []
    assert doc["provenance"]["study_hash"] == results.spec.problem_hash()


def test_the_same_trial_exported_twice_gives_the_same_bytes(results, tmp_path, monkeypatch):
    """An approved file can be re-derived: the export carries the trial's completion time,
    not the export's (a lab's change control: approve file X, deploy exactly X)."""
    import datetime as dt

    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    export(results.results_dir, a, knee=True)

    class Later(dt.datetime):  # the second export an hour later
        @classmethod
        def now(cls, tz=None):
            return dt.datetime.now(tz) + dt.timedelta(hours=1)

    monkeypatch.setattr("ehfls_tune.rig.gainfile._dt.datetime", Later)
    export(results.results_dir, b, knee=True)
    assert a.read_bytes() == b.read_bytes()
    doc = yaml.safe_load(a.read_text())
    study = optuna.load_study(study_name="exp", storage=results.storage)
    done = study.trials[doc["provenance"]["trial"]].datetime_complete.astimezone(dt.UTC)
    assert doc["provenance"]["created_utc"] == done.strftime("%Y-%m-%dT%H:%M:%SZ")
    # the numeric stack that produced the numbers, in the gain file and in study.json
    from importlib.metadata import version

    for name in ("numpy", "scipy", "numba", "casadi", "cvxpy", "clarabel", "optuna", "cmaes"):
        assert doc["provenance"]["versions"][name] == version(name)
    study_json = json.loads((results.results_dir / "study.json").read_text())
    assert study_json["versions"] == doc["provenance"]["versions"]


@pytest.mark.parametrize("fmt", ["matlab", "c-header"])
def test_matlab_and_c_header_values_equal_yaml(results, tmp_path, fmt):
    y = export(results.results_dir, tmp_path / "g.yaml", trial=None)
    path = tmp_path / ("g.m" if fmt == "matlab" else "g.h")
    doc = export(results.results_dir, path, fmt=fmt)
    text = path.read_text()
    for group in ("gains", "nominal_model", "valve"):
        for key, q in y[group].items():
            pat = (
                rf"ehfls\.{group}\.{key} = ([^;]+);"
                if fmt == "matlab"
                else rf"EHFLS_{group.upper()} = \{{[^}}]*?\.{key} = ([^,]+),"
            )
            m = re.search(pat, text, re.S)
            assert m, (group, key)
            assert float(m.group(1)) == q["value"], (group, key)
    # the whole-file checksum (schema 2) differs between two exports (created_utc); the .m/.h
    # carries the checksum of the YAML gain file of its own document
    from ehfls_tune.rig.gainfile import file_checksum, render_yaml

    assert doc["checksum"] in text and file_checksum(render_yaml(dict(doc))) == doc["checksum"]
    if fmt == "c-header":
        import shutil
        import subprocess

        if shutil.which("gcc"):
            c = tmp_path / "t.c"
            c.write_text(f'#include "{path}"\nint main(void){{return EHFLS_GAINS.h > 0 ? 0 : 1;}}\n')
            subprocess.run(["gcc", "-Wall", "-Werror", "-o", str(tmp_path / "t"), str(c)], check=True)
            assert subprocess.run([str(tmp_path / "t")]).returncode == 0


def _edit(path, fn):
    data = yaml.safe_load(path.read_text())
    fn(data)
    path.write_text(yaml.safe_dump(data, sort_keys=False))


@pytest.mark.parametrize(
    "edit, needle",
    [
        (
            lambda d: d["gains"]["h"].__setitem__("value", d["gains"]["h"]["value"] * 1.01),
            "checksum mismatch",
        ),
        (lambda d: d.__setitem__("colour", "red"), "colour: unknown key"),
        (lambda d: d["gains"]["h"].__setitem__("unit", "Hz"), "gains.h.unit 'Hz'; expected '1/s'"),
        (lambda d: d.__setitem__("schema_version", 99), "newer than this toolkit reads"),
        (
            lambda d: d["gains"]["c1"].__setitem__("value", float("nan")),
            "gains.c1.value: value must be finite",
        ),
        (lambda d: d.__setitem__("controller", "pi"), "unknown gain 'h' for controller 'pi'"),
        (lambda d: d["gains"].pop("beta"), "missing beta"),
        (lambda d: d["valve"]["u_max"].__setitem__("unit", "mV"), "valve.u_max.unit"),
        (lambda d: d["gains"]["h"].__setitem__("value", -1.0), "out of domain"),
    ],
)
def test_loading_refuses(results, tmp_path, edit, needle):
    p = tmp_path / "g.yaml"
    export(results.results_dir, p)
    _edit(p, edit)
    with pytest.raises(GainFileError) as exc:
        load_gain_file(p)
    assert needle in str(exc.value) and str(p) in str(exc.value)
    r = CliRunner().invoke(main, ["check", str(p)])
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1
    r = CliRunner().invoke(main, ["simulate", "--gains", str(p), "--json"])
    assert r.exit_code == 2


def test_check_passes_fresh_and_detects_drift_naming_the_scenario(results, tmp_path):
    p = tmp_path / "g.yaml"
    export(results.results_dir, p)
    rep = check_file(p)
    assert rep["ok"] and rep["reproduces"], rep
    r = CliRunner().invoke(main, ["check", str(p), "--json"])
    assert r.exit_code == 0 and json.loads(r.output)["reproduces"] is True
    key = "rmse_N@multisine/random/ideal"
    _edit(
        p,
        lambda d: d["provenance"]["per_scenario"].__setitem__(
            key, d["provenance"]["per_scenario"][key] * 1.001
        ),
    )
    assert CliRunner().invoke(main, ["check", str(p)]).exit_code == 2  # the checksum covers the provenance
    from ehfls_tune.rig.gainfile import file_checksum  # re-seal: a recorded value that drifted

    text = re.sub(r"(?m)^checksum: .*$", "", p.read_text()).rstrip("\n") + "\n"
    p.write_text(text + f"checksum: {file_checksum(text)}\n")
    rep = check_file(p)
    assert not rep["ok"] and rep["drift"][0]["scenario"] == "multisine/random/ideal"
    r = CliRunner().invoke(main, ["check", str(p)])
    assert r.exit_code == 1 and "multisine/random/ideal" in r.output


def test_simulate_accepts_the_gain_file(results, tmp_path):
    p = tmp_path / "g.yaml"
    doc = export(results.results_dir, p)
    r = CliRunner().invoke(
        main, ["simulate", "--gains", str(p), "--disturbance", "step", "--duration", "0.5", "--json"]
    )
    assert r.exit_code == 0, r.output
    assert json.loads(r.output)["rmse_N"] == pytest.approx(
        doc["provenance"]["per_scenario"]["rmse_N@sine/step/ideal"], rel=1e-12
    )


def test_violating_trial_refused_unless_forced(results, tmp_path):
    import pandas as pd

    df = pd.read_csv(results.results_dir / "trials.csv")
    bad = df[~df.feasible]
    assert len(bad) and df.feasible.any()
    n = int(bad.number.iloc[0])
    with pytest.raises(ExportError, match="refused"):
        export(results.results_dir, tmp_path / "x.yaml", trial=n)
    doc = export(results.results_dir, tmp_path / "x.yaml", trial=n, force=True)
    assert doc["certificates"]["violations"]
    assert (
        load_gain_file(tmp_path / "x.yaml").doc.certificates.violations == doc["certificates"]["violations"]
    )


def test_committed_json_schema_is_current():
    assert json.loads(SCHEMA_FILE.read_text()) == json.loads(json.dumps(json_schema()))


# ------------------------------------------------------------ derived files of an approved YAML


@pytest.mark.parametrize("ext", ["h", "m"])
def test_export_from_an_approved_yaml_equals_the_results_export_and_checks(results, tmp_path, ext):
    """Approve g.yaml, deploy exactly g.yaml: ``export --from`` writes the .h / .m of that
    file (its checksum and name), the same bytes as the results-folder export beside it and
    every time; ``check g.h`` / ``check g.m`` confirm it, and name the first edited value."""
    rig = tmp_path / "rig"
    rig.mkdir()
    approved = export(results.results_dir, rig / "g.yaml")
    from_results = rig / f"g.{ext}"
    export(results.results_dir, from_results)
    runner = CliRunner()
    a, b = tmp_path / f"a.{ext}", tmp_path / f"b.{ext}"
    for out in (a, b):
        r = runner.invoke(main, ["export", "--from", str(rig / "g.yaml"), "-o", str(out), "--json"])
        assert r.exit_code == 0, r.output
        assert json.loads(r.output)["checksum"] == approved["checksum"]
    assert a.read_bytes() == b.read_bytes()
    text = a.read_text()
    assert approved["checksum"] in text and "gain file: rig/g.yaml" in text.splitlines()[1]
    # the same bytes as exporting the results folder next to the YAML (it names g.yaml)
    c = rig / f"c.{ext}"
    assert runner.invoke(main, ["export", "--from", str(rig / "g.yaml"), "-o", str(c)]).exit_code == 0
    assert c.read_bytes() == from_results.read_bytes()
    for path in (a, from_results):
        r = runner.invoke(main, ["check", str(path), "--json"])
        assert r.exit_code == 0, r.output
        rep = json.loads(r.output)
        assert rep["ok"] and rep["identical"] and rep["values_compared"] > 20
        assert rep["checksum"] == approved["checksum"]
    # an edited value: exit 1, the key and both values
    key = "EHFLS_GAINS.c1" if ext == "h" else "ehfls.gains.c1"
    c1 = approved["gains"]["c1"]["value"]
    edited = text.replace(f".c1 = {c1!r}", f".c1 = {c1 * 1.001!r}")
    assert edited != text
    a.write_text(edited)
    r = runner.invoke(main, ["check", str(a)])
    assert r.exit_code == 1 and key in r.output and repr(c1) in r.output, r.output
    rep = json.loads(runner.invoke(main, ["check", str(a), "--json"]).output)
    assert rep["first_difference"] == {"key": key, "in_file": repr(c1 * 1.001), "in_yaml": repr(c1)}
    # values intact, another line edited: exit 1 with the line
    a.write_text(text.replace("study exp trial", "study other trial"))
    rep = json.loads(runner.invoke(main, ["check", str(a), "--json"]).output)
    assert not rep["ok"] and rep["values_equal"] and rep["first_difference"]["line"] == 3
    # --against names the YAML explicitly; a YAML of other gains differs from the file
    n = next(t for t in range(6) if t != approved["provenance"]["trial"])
    export(results.results_dir, tmp_path / "other.yaml", trial=n, force=True)
    r = runner.invoke(main, ["check", str(b), "--against", str(tmp_path / "other.yaml"), "--json"])
    first = json.loads(r.output)["first_difference"]
    assert r.exit_code == 1 and first["key"] == {"h": "EHFLS_CHECKSUM", "m": "ehfls.checksum"}[ext]


def test_export_from_and_check_of_derived_files_refuse_bad_input(results, tmp_path):
    runner = CliRunner()
    y = tmp_path / "g.yaml"
    export(results.results_dir, y)
    h = tmp_path / "g.h"
    assert runner.invoke(main, ["export", "--from", str(y), "-o", str(h)]).exit_code == 0
    cases = [
        (["export", "--from", str(y), "-o", str(tmp_path / "x.yaml")], "the YAML is the approved file"),
        (["export", "--from", str(y), "--trial", "1", "-o", str(tmp_path / "x.h")], "--from"),
        (["export", str(results.results_dir), "--from", str(y), "-o", str(tmp_path / "x.h")], "not both"),
        (["export", "--from", str(tmp_path / "none.yaml"), "-o", str(tmp_path / "x.h")], "none.yaml"),
        (["check", str(h), "--code", str(tmp_path)], "--against"),
        (["check", str(y), "--against", str(y)], "FILE.h or FILE.m"),
    ]
    for args, needle in cases:
        r = runner.invoke(main, args)
        assert r.exit_code == 2 and needle in r.output and len(r.output.strip().splitlines()) == 1, (
            args,
            r.output,
        )
    assert not (tmp_path / "x.h").exists()
    # the approved YAML edited after approval: neither derived nor accepted as reference
    _edit(y, lambda d: d["gains"]["h"].__setitem__("value", d["gains"]["h"]["value"] * 1.01))
    for args in (["export", "--from", str(y), "-o", str(tmp_path / "x.h")], ["check", str(h)]):
        r = runner.invoke(main, args)
        assert r.exit_code == 2 and "checksum mismatch" in r.output, r.output
    y.unlink()  # the named YAML missing
    r = runner.invoke(main, ["check", str(h)])
    assert r.exit_code == 2 and "g.yaml" in r.output and "--against" in r.output
