"""The paper's Tables 2–3 (model/paper_tables.py): complete, ordered as the paper reports, and
the numbers the committed comparison report (tests/data/results/tiny_compare) prints."""

from __future__ import annotations

from pathlib import Path

from ehfls_tune.model.paper_tables import PAPER_TABLES

COMPARISON_MD = Path(__file__).resolve().parents[1] / "data/results/tiny_compare/comparison.md"


def test_every_controller_and_disturbance_and_the_papers_ranking():
    assert set(PAPER_TABLES) == {(c, d) for c in ("pi", "abc", "rasmc") for d in ("step", "random")}
    for d in ("step", "random"):
        for i in (0, 1):  # peak and RMSE: RASMC < ABC < PI (the paper's conclusion)
            assert PAPER_TABLES[("rasmc", d)][i] < PAPER_TABLES[("abc", d)][i] < PAPER_TABLES[("pi", d)][i]
    for c in ("pi", "abc", "rasmc"):
        for d in ("step", "random"):
            peak, rmse = PAPER_TABLES[(c, d)]
            assert 0 < rmse < peak  # an RMS never exceeds the peak
        # the random disturbance is the harder case for every controller
        assert all(r > s for r, s in zip(PAPER_TABLES[(c, "random")], PAPER_TABLES[(c, "step")]))


def test_committed_comparison_report_prints_these_numbers():
    rows = [line.split("|")[1:-1] for line in COMPARISON_MD.read_text().splitlines() if line.startswith("| ")]
    body = [[c.strip() for c in r] for r in rows[1:]]  # rows[0] is the header
    assert len(body) == 12
    for r in body:
        controller, scenario, paper_peak, paper_rmse = r[0], r[2], r[-2], r[-1]
        peak, rmse = PAPER_TABLES[(controller, scenario.split("/")[1])]
        assert (float(paper_peak), float(paper_rmse)) == (peak, rmse)
