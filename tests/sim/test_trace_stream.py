"""Streamed traces (time chunks of the engine) are the in-memory traces, bit for bit."""

import numpy as np
import pytest
from click.testing import CliRunner

from ehfls_tune.cli import main
from ehfls_tune.control import get_controller
from ehfls_tune.model.scenarios import Scenario, Uncertainty
from ehfls_tune.sim.simulate import METRIC_NAMES, simulate, simulate_to_csv


@pytest.mark.parametrize("name, override", [("pi", {}), ("abc", {}), ("rasmc", dict(eps1=0, eps2=0, eps3=0))])
def test_time_chunks_reproduce_metrics_and_traces(name, override):
    """Chunks of 37 samples across 20 sampled plants (two lane blocks), rig sensors (delay,
    noise, quantisation) and, for the paper's ABC, runs that diverge mid-chunk."""
    sc = [
        Scenario(
            duration_s=0.4, disturbance="random", sensors="rig", uncertainty=Uncertainty(n_plants=20, seed=3)
        ),
        Scenario(duration_s=0.4, reference="multisine", disturbance="step"),
    ]
    s = get_controller(name)
    g, o = [s.resolve("paper", override)] * 2, s.resolve_options("paper")
    full = simulate(s, g, sc, options=o, traces=True)
    chunks = []
    part = simulate(
        s, g, sc, options=o, trace_sink=lambda k0, tr: chunks.append((k0, tr.copy())), chunk_samples=37
    )
    assert [k0 for k0, _ in chunks] == list(range(0, 400, 37)) and part.traces is None
    assert np.array_equal(np.concatenate([tr for _, tr in chunks], axis=-1), full.traces, equal_nan=True)
    for m in METRIC_NAMES + ("diverged",):
        assert np.array_equal(getattr(full, m), getattr(part, m)), m
    assert np.array_equal(full.diverged_at_s, part.diverged_at_s, equal_nan=True)
    if name == "abc":
        assert full.diverged.any()


def test_streamed_csv_equals_the_trace_frame(tmp_path):
    s = get_controller("rasmc")
    g, o = s.resolve("paper", dict(eps1=0, eps2=0, eps3=0)), s.resolve_options("paper")
    sc = Scenario(duration_s=0.5, disturbance="step")
    sizes = []
    res = simulate_to_csv(tmp_path / "t.csv", s, g, sc, on_size=sizes.append, chunk_samples=64, options=o)
    ref = simulate(s, g, sc, options=o, traces=True)
    assert (tmp_path / "t.csv").read_text() == ref.trace_frame().to_csv(index=False)
    assert res.rmse_N == ref.rmse_N
    assert sizes and abs(sizes[0] - (tmp_path / "t.csv").stat().st_size) < 0.2 * sizes[0]
    r = CliRunner().invoke(
        main,
        [
            "simulate",
            "--controller",
            "rasmc",
            "--preset",
            "paper",
            "--gain",
            "eps1=0",
            "--gain",
            "eps2=0",
            "--gain",
            "eps3=0",
            "--disturbance",
            "step",
            "--duration",
            "0.5",
            "--trace",
            str(tmp_path / "cli.csv"),
        ],
    )
    assert r.exit_code == 0, r.output
    # the CLI writes a rig log (calibration/log.py): the log columns, then the trace columns
    from ehfls_tune.calibration.log import log_frame, log_table

    simulate_to_csv(tmp_path / "log.csv", s, g, sc, chunk_samples=64, options=o, table=log_table)
    assert (tmp_path / "log.csv").read_text() == log_frame(ref).to_csv(index=False)
    marker, body = (tmp_path / "cli.csv").read_text().split("\n", 1)  # first line: the toolkit's marker
    assert marker.startswith("# ehfls_tune simulated trace")
    assert body == (tmp_path / "log.csv").read_text()
