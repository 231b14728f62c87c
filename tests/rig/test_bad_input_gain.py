"""Issue 11, gain-file / check / simulate / scenario-file / output-path side: every hostile
input through the CLI ends in exit status 2 and one line naming the offender, with no
traceback, and leaves the files already there byte-identical."""

from __future__ import annotations

import hashlib
import json
import os
import resource
import signal
import subprocess
import sys
from pathlib import Path
from unittest import mock

import pytest
from click.testing import CliRunner
from gainfile_cases import DATA, assert_one_line_error, edited, make_gain_file, seal

from ehfls_tune.cli import main
from ehfls_tune.rig.gainfile import GainFileError, load_gain_file

SECRET = "SECRET-FIRST-LINE-4711"


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    d = tmp_path_factory.mktemp("hostile")
    make_gain_file(d / "g.yaml")
    (d / "secret.txt").write_text(SECRET + "\nmore\n")
    (d / "old.csv").write_text("previous trace\n")
    (d / "old.png").write_bytes(b"previous figure")
    (d / "a_folder").mkdir()
    return d


def _snapshot(*folders: Path) -> dict:
    return {
        p: hashlib.sha256(p.read_bytes()).hexdigest()
        for f in folders
        for p in sorted(f.rglob("*"))
        if p.is_file()
    }


def run(work, args, needles):
    before = _snapshot(work, DATA / "tiny_step")
    r = CliRunner().invoke(main, [str(a).replace("{W}", str(work)) for a in args])
    line = assert_one_line_error(r, *[n.replace("{W}", str(work)) for n in needles])
    assert SECRET not in r.output  # never echo a foreign file's content
    assert _snapshot(work, DATA / "tiny_step") == before
    assert not list(work.rglob(".*.tmp*"))  # no temp file left behind
    return line


# ------------------------------------------------------------------ gain files (check FILE)


def _sc(d):
    return d["provenance"]["scenarios"][0]


GAIN_EDITS = {
    "reference bogus": (
        lambda d: _sc(d).update(reference="bogus"),
        ["provenance.scenarios.0.reference", "'bogus'"],
    ),
    "duration -5": (lambda d: d["provenance"].update(duration_s=-5), ["provenance.duration_s", "0.01"]),
    "duration 1e9": (lambda d: d["provenance"].update(duration_s=1e9), ["provenance.duration_s", "3600"]),
    "n_sub -3": (lambda d: d["provenance"].update(n_sub=-3), ["provenance.n_sub", "1"]),
    "n_sub 1e8": (lambda d: d["provenance"].update(n_sub=100_000_000), ["provenance.n_sub", "1000"]),
    "n_plants 1e5": (
        lambda d: _sc(d).update(uncertainty={"n_plants": 100_000}),
        ["provenance.scenarios.0.uncertainty.n_plants", "4096"],
    ),
    "run over budget": (
        lambda d: (d["provenance"].update(duration_s=3600), _sc(d).update(uncertainty={"n_plants": 8})),
        ["provenance.scenarios", "allowed: at most"],
    ),
    "substeps over budget": (
        lambda d: d["provenance"].update(duration_s=3000, n_sub=1000),
        ["provenance.n_sub", "allowed: at most"],
    ),
    "100 scenarios": (
        lambda d: d["provenance"].update(scenarios=[{"seed": i} for i in range(100)]),
        ["provenance.scenarios", "at most 64"],
    ),
    "scenario not a mapping": (
        lambda d: d["provenance"].update(scenarios=["sine"]),
        ["provenance.scenarios.0"],
    ),
    "foreign reference_file": (
        lambda d: _sc(d).update(reference="file", reference_file="{W}/secret.txt"),
        ["{W}/secret.txt", "needs columns 't'"],
    ),
    "reference_file with multisine": (
        lambda d: _sc(d).update(reference_file="{W}/secret.txt"),
        ["reference_file is read only with reference 'file'"],
    ),
    "missing reference_file": (
        lambda d: _sc(d).update(reference="file", reference_file="{W}/nope.csv"),
        ["nope.csv", "cannot read"],
    ),
    "line break in study": (lambda d: d["provenance"].update(study="a\nb"), ["provenance.study", "one line"]),
    "unknown provenance key": (
        lambda d: d["provenance"].update(colour="red"),
        ["provenance.colour: unknown key"],
    ),
    "inf objective": (
        lambda d: d["provenance"].update(objectives={"rmse_mean": float("inf")}),
        ["provenance.objectives.rmse_mean", "finite"],
    ),
    "huge seed": (lambda d: d["provenance"].update(seed=10**30), ["provenance.seed"]),
    "sample rate 1e300": (lambda d: d.update(sample_rate_hz=1e300), ["sample_rate_hz", "1000 Hz only"]),
    # the loop's rate only: the gains are per sample of the 1 kHz loop (a 500 Hz file would
    # silently simulate, re-check and certify another loop; plant files have the same rule)
    "sample rate 500": (lambda d: d.update(sample_rate_hz=500.0), ["sample_rate_hz 500 Hz", "1000 Hz only"]),
    "sample rate 2000": (lambda d: d.update(sample_rate_hz=2000), ["sample_rate_hz 2000 Hz", "1000 Hz only"]),
    "sample rate 999.9": (
        lambda d: d.update(sample_rate_hz=999.9),
        ["sample_rate_hz 999.9 Hz", "1000 Hz only"],
    ),
    "sample rate 1": (lambda d: d.update(sample_rate_hz=1), ["sample_rate_hz 1 Hz", "1000 Hz only"]),
    "sample rate 0": (lambda d: d.update(sample_rate_hz=0), ["sample_rate_hz 0 Hz", "1000 Hz only"]),
    "sample rate text": (lambda d: d.update(sample_rate_hz="1 kHz"), ["sample_rate_hz", "number"]),
    "schema_version 0": (lambda d: d.update(schema_version=0), ["schema_version"]),
    "schema_version 99": (lambda d: d.update(schema_version=99), ["newer than this toolkit reads"]),
}


@pytest.mark.parametrize("name", list(GAIN_EDITS))
def test_hostile_provenance_refused_by_check_and_simulate(work, name):
    edit, needles = GAIN_EDITS[name]

    def fill(d):
        edit(d)
        for s in d["provenance"].get("scenarios", []):
            if isinstance(s, dict) and "reference_file" in s:
                s["reference_file"] = s["reference_file"].replace("{W}", str(work))

    p = edited(work / "g.yaml", fill, work / "bad.yaml")
    try:
        run(work, ["check", p], [str(p)] + needles)
        if not name.startswith(("foreign", "missing", "run over", "substeps")):  # simulate reads no scenario
            run(work, ["simulate", "--gains", p, "--duration", "0.05"], [str(p)] + needles)
    finally:
        p.unlink()


def _text_case(work, text_or_bytes, name="bad.yaml"):
    p = work / name
    (p.write_bytes if isinstance(text_or_bytes, bytes) else p.write_text)(text_or_bytes)
    return p


TEXT_CASES = {
    "alias bomb in provenance.scenarios": (
        lambda t: seal(t.replace("  scenarios:\n", "  scenarios: &a [*a]\n  old_scenarios:\n")),
        ["aliases", "anchors"],
    ),
    "billion laughs": (
        lambda t: seal(
            "l0: &l0 [x, x, x, x, x, x, x, x, x]\n"
            + "".join(f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]\n" for i in range(1, 10))
            + t
        ),
        ["anchors"],
    ),
    "duplicate key": (
        lambda t: seal(t.replace("  duration_s:", "  n_sub: 3\n  duration_s:")),
        ["duplicate key"],
    ),
    "edited provenance, not re-sealed": (
        lambda t: t.replace("duration_s: 0.5", "duration_s: 0.4"),
        ["checksum mismatch"],
    ),
    "edited comment, not re-sealed": (
        lambda t: t.replace("# ehfls_tune", "# EHFLS_tune", 1),
        ["checksum mismatch"],
    ),
    "checksum line removed": (lambda t: t[: t.index("checksum:")], ["checksum"]),
    "binary junk": (lambda t: t.encode()[:200] + b"\x00\xff\xfe" * 50, ["binary"]),
    "latin-1 byte": (lambda t: t.encode().replace(b"tiny_step", b"tiny_\xe9step"), ["not UTF-8"]),
    "2 MB": (lambda t: t + "#" * 2_000_000, ["allowed: at most"]),
    "5000-digit integer": (
        lambda t: seal(t.replace("  seed: 1\n", "  seed: " + "9" * 5000 + "\n")),
        ["out of range"],
    ),
    "nested 100000 deep": (lambda t: "x: " + "[" * 100_000 + "]" * 100_000 + "\n", ["nested too deeply"]),
    "a list": (lambda t: "- 1\n- 2\n", ["expected a gain-file mapping"]),
    "empty": (lambda t: "", ["expected a gain-file mapping"]),
}


@pytest.mark.parametrize("name", list(TEXT_CASES))
def test_hostile_gain_file_text_refused(work, name):
    make, needles = TEXT_CASES[name]
    p = _text_case(work, make((work / "g.yaml").read_text()))
    try:
        line = run(work, ["check", p], [])
        assert str(p) in line and any(n in line for n in needles), line
    finally:
        p.unlink()


PLANT_FILE = Path(__file__).resolve().parents[2] / "studies" / "calibration" / "true_plant.yaml"


@pytest.mark.parametrize("command", [["check"], ["simulate", "--duration", "0.05", "--gains"]])
def test_a_plant_file_given_as_a_gain_file_is_named_so(work, command):
    """The reverse of plant files' "not a plant file (a gain file …)" (issue 21, class 7)."""
    p = work / "plant.yaml"
    p.write_bytes(PLANT_FILE.read_bytes())
    try:
        run(work, [*command, p], [str(p), "not a gain file (a plant file", "--plant"])
    finally:
        p.unlink()


@pytest.mark.parametrize("suffix, kind", [(".m", "MATLAB"), (".h", "C header")])
def test_check_of_generated_m_and_h_files_points_to_the_yaml(work, suffix, kind):
    p = _text_case(work, "% whatever\n", "gains" + suffix)
    try:
        run(work, ["check", p], [str(p), kind, "YAML gain file", "generated from it"])
    finally:
        p.unlink()


@pytest.mark.parametrize(
    "extra",
    [["--option", "scaling=paper"], ["--preset", "paper"], ["--gain", "kp=1"], ["--controller", "pi"]],
)
def test_check_file_refuses_gain_set_options(work, extra):
    run(work, ["check", work / "g.yaml", *extra], ["not both", extra[0]])


def test_fresh_gain_file_passes_check_and_schema_1_files_still_load(work):
    r = CliRunner().invoke(main, ["check", str(work / "g.yaml"), "--json"])
    assert r.exit_code == 0, r.output
    rep = json.loads(r.output)
    assert rep["reproduces"] and rep["provenance_checksummed"] is True
    old = load_gain_file(DATA / "tiny_step" / "best.yaml")  # committed, schema 1
    assert old.doc.schema_version == 1 and old.gains == load_gain_file(work / "g.yaml").gains


# ------------------------------------------------------------------ simulate: scenario files, flags

CSV_CASES = {
    "only a header": ("t,F_ref\n", ["only a header"]),
    "text cell": ("t,F_ref\n0,1\n1,abc\n2,3\n", ["data row 2", "'F_ref'", "not a number", "allowed"]),
    "1e308 cell": ("t,F_ref\n0,1\n1,1e308\n2,3\n", ["data row 2", "'F_ref'", "out of range", "1e+07"]),
    "NaN": ("t,F_ref\n0,1\n1,NaN\n2,3\n", ["data row 2", "NaN", "allowed"]),
    "non-monotone time": ("t,F_ref\n0,1\n2,1\n1,1\n3,1\n", ["data row 3", "'t'", "strictly increasing"]),
    "row longer than header": ("t,F_ref\n0,1,2\n1,1\n", ["more fields than the header"]),
    "foreign file": (SECRET + "\n", ["needs columns 't'"]),
    "no rows at all": ("", ["empty"]),
}


@pytest.mark.parametrize("name", list(CSV_CASES))
def test_bad_reference_csv_one_line(work, name):
    text, needles = CSV_CASES[name]
    p = _text_case(work, text, "sig.csv")
    try:
        run(
            work,
            [
                "simulate",
                "--controller",
                "pi",
                "--preset",
                "paper",
                "--reference",
                "file",
                "--reference-file",
                p,
                "--duration",
                "1",
            ],
            [str(p)] + needles,
        )
        p.write_text(text.replace("F_ref", "x_d"))
        run(
            work,
            [
                "simulate",
                "--controller",
                "pi",
                "--preset",
                "paper",
                "--disturbance",
                "file",
                "--disturbance-file",
                p,
                "--duration",
                "1",
            ],
            [str(p)] + [n.replace("F_ref", "x_d") for n in needles if n != "1e+07"],
        )
    finally:
        p.unlink()


@pytest.mark.parametrize(
    "args, needle",
    [
        (
            ["--reference", "sine", "--reference-file", "{W}/old.csv"],
            "reference_file is read only with reference 'file'",
        ),
        (["--disturbance", "step", "--disturbance-file", "{W}/old.csv"], "disturbance_file is read only"),
        (["--reference-file", "{W}/old.csv"], "(got 'sine')"),
    ],
)
def test_signal_file_without_file_signal_refused(work, args, needle):
    run(work, ["simulate", "--controller", "pi", "--preset", "paper", *args], [needle])


# ------------------------------------------------------------------ output paths

SIM = ["simulate", "--controller", "pi", "--preset", "paper", "--duration", "0.05"]
OUTPUT_CASES = [
    (SIM + ["--trace", "{W}/missing/t.csv"], ["{W}/missing", "does not exist"]),
    (SIM + ["--trace", "{W}/a_folder"], ["a_folder", "is a folder"]),
    (SIM + ["--trace", "/dev/full"], ["/dev/full", "No space left"]),
    (SIM + ["--trace", "/proc/version"], ["/proc/version"]),
    (SIM + ["--plot", "{W}/missing/f.png"], ["{W}/missing", "does not exist"]),
    (SIM + ["--plot", "{W}/a_folder"], ["a_folder", "is a folder"]),
    (SIM + ["--plot", "/dev/full"], ["/dev/full", "No space left"]),
    (SIM + ["--plot", "{W}/f.txt"], ["f.txt", "extension '.txt' not allowed"]),
    (["export", DATA / "tiny_step", "-o", "{W}/missing/g.yaml"], ["{W}/missing", "does not exist"]),
    (["export", DATA / "tiny_step", "-o", "{W}/a_folder"], ["a_folder", "is a folder"]),
    (["report", DATA / "tiny_step", "-o", "{W}/missing/r.html"], ["{W}/missing", "does not exist"]),
    (["report", DATA / "tiny_step", "-o", "{W}/a_folder"], ["a_folder", "is a folder"]),
    (["paper-comparison", "-o", "{W}/old.csv"], ["old.csv", "not a folder"]),
    (["paper-comparison", "-o", "/dev/full"], ["/dev/full", "not a folder"]),
    (["paper-comparison", "-o", "/proc/nope/x"], ["/proc/nope/x", "cannot create"]),
]


@pytest.mark.parametrize(
    "args, needles", OUTPUT_CASES, ids=[" ".join(map(str, a[-3:])) for a, _ in OUTPUT_CASES]
)
def test_unwritable_output_one_line_and_nothing_clobbered(work, args, needles):
    run(work, args, needles)


def test_export_and_report_to_dev_full_one_line(work):
    run(work, ["export", DATA / "tiny_step", "-o", "/dev/full"], ["/dev/full", "No space left"])
    run(work, ["report", DATA / "tiny_step", "-o", "/dev/full"], ["/dev/full", "No space left"])


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_folder_one_line(work):
    ro = work / "ro"
    ro.mkdir(exist_ok=True)
    (ro / "t.csv").write_text("previous\n")
    ro.chmod(0o555)
    try:
        run(work, SIM + ["--trace", ro / "t.csv"], [str(ro / "t.csv")])
        assert (ro / "t.csv").read_text() == "previous\n"
    finally:
        ro.chmod(0o755)


def _limit_file_size():
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG
    resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))


@pytest.mark.parametrize("flag, name", [("--trace", "own.csv"), ("--plot", "own.png")])
def test_write_failing_midway_keeps_the_previous_file(work, flag, name):
    """A disk that fills up mid-write (file size limit): one line, exit 2, old file intact
    (the old file: an earlier output of the toolkit, replaced with --force)."""
    target = work / name
    if not target.exists():
        r = CliRunner().invoke(main, [*SIM, flag, str(target)])
        assert r.exit_code == 0, r.output
    before = target.read_bytes()
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "ehfls_tune.cli",
            "simulate",
            "--controller",
            "pi",
            "--preset",
            "paper",
            "--duration",
            "2",
            flag,
            str(target),
            "--force",
        ],
        capture_output=True,
        text=True,
        preexec_fn=_limit_file_size,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert len(r.stderr.strip().splitlines()) == 1 and str(target) in r.stderr and "Traceback" not in r.stderr
    assert target.read_bytes() == before
    assert not list(work.glob(".*.tmp*"))


# ------------------------------------------------------------------ diverged simulate


def test_diverged_simulate_says_so_and_exits_1(work):
    args = ["simulate", "--controller", "abc", "--preset", "paper", "--duration", "0.2"]
    r = CliRunner().invoke(main, args + ["--json"])
    assert r.exit_code == 1, r.output
    data = json.loads(r.output)
    assert data["diverged"] is True and 0 <= data["diverged_at_s"] < 0.2
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 1 and f"YES, at t = {data['diverged_at_s']:.3f} s" in r.output
    assert "up to the divergence" in r.output
    from ehfls_tune.report import figures

    with mock.patch.object(figures, "plot_traces") as plot:
        r = CliRunner().invoke(main, args + ["--plot", str(work / "d.png")])
    assert r.exit_code == 1 and "DIVERGED at t = " in plot.call_args.kwargs["title"]
    ok = CliRunner().invoke(
        main,
        [
            "simulate",
            "--controller",
            "pi",
            "--gain",
            "kp=1e-5",
            "--gain",
            "ki=1e-5",
            "--duration",
            "0.2",
            "--json",
        ],
    )
    assert ok.exit_code == 0 and json.loads(ok.output)["diverged"] is False


# ------------------------------------------------------------------ the checksum covers every byte


def test_editing_any_byte_of_the_provenance_fails_the_checksum(work):
    """Schema 1 left the provenance outside the checksum; schema 2 covers every byte."""
    from ehfls_tune.rig.gainfile import file_checksum

    text = (work / "g.yaml").read_text()
    recorded = load_gain_file(work / "g.yaml").doc.checksum
    start, end = text.index("provenance:"), text.index("certificates:")
    p = work / "byte.yaml"
    by_checksum = 0
    for i in range(start, end):
        c = text[i]
        for new in ("0" if c != "0" else "1", " " if c != " " else "x"):
            edited_text = text[:i] + new + text[i + 1 :]
            assert file_checksum(edited_text) != recorded, (i, c, new)
            if i % 10:
                continue  # the loader on every 10th byte (time)
            p.write_text(edited_text)
            with pytest.raises(GainFileError) as exc:  # refused: by the schema, or else by the checksum
                load_gain_file(p)
            by_checksum += "checksum mismatch" in str(exc.value)
    p.unlink()
    assert by_checksum > 0.04 * (end - start)  # edits that still validate are caught by the checksum


def test_report_refuses_an_edited_gain_file(work):
    """An edited gain file is evidence of nothing: report names only files that pass their
    checksum (issue 21, class 3); nothing is written."""
    p = edited(
        work / "g.yaml",
        lambda d: d["gains"]["kp"].update(value=2 * d["gains"]["kp"]["value"]),
        work / "edited.yaml",
        False,
    )
    out = work / "r.html"
    try:
        run(
            work,
            ["report", DATA / "tiny_step", "-o", out, "--gain-file", p],
            [str(p), "not usable", "checksum"],
        )
        assert not out.exists()
    finally:
        p.unlink()
