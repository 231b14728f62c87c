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
