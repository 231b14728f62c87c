"""Property-based fuzzing (Hypothesis) of gain files through `ehfls-tune check FILE`.

A valid exported gain file is mutated — provenance values, types and sizes (re-sealed with
a correct checksum, as a hostile editor would, or not), YAML aliases and tags, binary
junk, cuts — and every document must be either accepted and valid (exit 0/1, the loader
returns) or refused with exit 2 and one line; never a traceback, never a hang.

To keep each case fast, the certificates (gain-side, covered by test_sampled_data /
test_q_matrix) are stubbed and check's re-simulation budget is lowered: the property
holds for any budget, and the refusals happen before anything is simulated.
"""

from __future__ import annotations

from unittest import mock

import pytest
import yaml
from click.testing import CliRunner
from gainfile_cases import make_gain_file, seal
from hang_guard import time_limit
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from ehfls_tune.cli import main
from ehfls_tune.rig.gainfile import YAML_HEADER, load_gain_file

CASE_TIMEOUT_S = 20


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzz")
    p = make_gain_file(d / "g.yaml")
    return d, p.read_text()


def check_property(path) -> None:
    with (
        mock.patch("ehfls_tune.rig.export.certificates_for", return_value=({}, [])),
        mock.patch.multiple("ehfls_tune.rig.gainfile", MAX_CHECK_SAMPLES=20_000, MAX_CHECK_SUBSTEPS=400_000),
        time_limit(CASE_TIMEOUT_S),
    ):
        r = CliRunner().invoke(main, ["check", str(path)])
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert "Traceback" not in r.output
    assert r.exit_code in (0, 1, 2), (r.exit_code, r.output)
    event(f"exit {r.exit_code}")
    lines = [ln for ln in r.output.splitlines() if ln.strip()]
    if r.exit_code == 2:
        assert len(lines) == 1 and lines[0].startswith("ehfls-tune: error"), r.output
        assert str(path) in lines[0] or repr(str(path)) in lines[0], lines[0]
    else:  # accepted: it really is a valid gain file
        assert "schema and checksum ok" in lines[0], r.output
        load_gain_file(path)


scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=30),
    st.sampled_from(
        [
            "sine",
            "multisine",
            "file",
            "step",
            "random",
            "rig",
            "none",
            "/etc/hostname",
            "../../../etc/passwd",
            "",
            "1e9",
            "-5",
        ]
    ),
    st.integers(-5, 5000),
    st.floats(-10, 4000),
    st.integers(1, 20),
    st.floats(0.01, 1.0),
)
values = st.recursive(
    scalars,
    lambda kids: (
        st.lists(kids, max_size=4)
        | st.dictionaries(
            st.sampled_from(
                ["n_plants", "seed", "reference", "reference_file", "ranges", "x", "include_nominal"]
            ),
            kids,
            max_size=4,
        )
    ),
    max_leaves=12,
)

PATHS = [
    ("duration_s",),
    ("n_sub",),
    ("seed",),
    ("trial",),
    ("study",),
    ("study_hash",),
    ("origin",),
    ("objectives",),
    ("per_scenario",),
    ("scenarios",),
    ("created_utc",),
    ("toolkit_version",),
    ("scenarios", 0, "reference"),
    ("scenarios", 0, "disturbance"),
    ("scenarios", 0, "sensors"),
    ("scenarios", 0, "seed"),
    ("scenarios", 0, "reference_file"),
    ("scenarios", 0, "disturbance_file"),
    ("scenarios", 0, "uncertainty"),
    ("scenarios", 0, "name"),
    ("scenarios", 0, "extra"),
    ("new_key",),
]


PLAUSIBLE = st.sampled_from(
    [
        0.5,
        0.25,
        4,
        2,
        1,
        0,
        "sine",
        "multisine",
        "step",
        "random",
        "ideal",
        "rig",
        None,
        {"n_plants": 3, "seed": 1},
        {"n_plants": 2, "include_nominal": True},
        [],
        {},
        [{"reference": "sine"}],
        {"rmse_mean": 1.0},
        "2026-12-13T00:00:00Z",
    ]
)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(path=st.sampled_from(PATHS), value=st.one_of(values, PLAUSIBLE), reseal=st.booleans())
def test_mutated_provenance_is_accepted_valid_or_refused(base, path, value, reseal):
    d, text = base
    doc = yaml.safe_load(text)
    doc.pop("checksum")
    target = doc["provenance"]
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    body = YAML_HEADER + yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)
    p = d / "fuzz.yaml"
    p.write_text(seal(body) if reseal else body + "checksum: sha256:" + "0" * 64 + "\n")
    check_property(p)


JUNK = [
    "&a ",
    "*a ",
    "&x [*x]",
    "!!python/object/apply:os.system ['true'] ",
    "!!binary AAAA ",
    "{",
    "[",
    "- ",
    "\t",
    ": ",
    "\n",
    "\n  extra: [",
    "\n  scenarios: &s [*s]\n",
    "? ",
    "%YAML 1.1\n",
    "---\n",
    "...\n",
    "'",
    '"',
    "#",
    "1e400",
    ".nan",
    "0x7fffffffffffffffffff",
    "2026-13-45",
]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(data=st.data(), reseal=st.booleans())
def test_mangled_text_is_accepted_valid_or_refused(base, data, reseal):
    d, text = base
    kind = data.draw(st.sampled_from(["insert", "cut", "bytes", "truncate"]))
    i = data.draw(st.integers(0, len(text)))
    if kind == "insert":
        out = (text[:i] + data.draw(st.sampled_from(JUNK) | st.text(max_size=8)) + text[i:]).encode()
    elif kind == "cut":
        out = (text[:i] + text[i + data.draw(st.integers(1, 200)) :]).encode()
    elif kind == "truncate":
        out = text[:i].encode()
    else:
        out = text.encode()[:i] + data.draw(st.binary(min_size=1, max_size=16)) + text.encode()[i:]
    if reseal:
        try:
            out = seal(out.decode("utf-8")).encode()
        except UnicodeDecodeError:
            pass
    p = d / "fuzz.yaml"
    p.write_bytes(out)
    check_property(p)
