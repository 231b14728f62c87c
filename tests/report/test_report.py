"""The HTML report (ehfls_tune.app.html_report): self-contained, figures embedded, tables equal
to trials.csv, and (when Chromium is installed) renders in a headless browser.

Data: the small committed results folders of tests/data/results (regenerate with
``python tests/data/make_results.py``).
"""

from __future__ import annotations

import base64
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from ehfls_tune.app.html_report import TOP_N, write_report

DATA = Path(__file__).resolve().parents[1] / "data" / "results"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


class _Tables(HTMLParser):
    """Tables of a page by id: header texts, and rows of (text, data-value, row class)."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: dict[str, dict] = {}
        self._table = self._row = self._cell = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._table = self.tables.setdefault(
                a.get("id") or f"table{len(self.tables)}", {"header": [], "rows": [], "classes": []}
            )
        elif self._table is not None and tag == "tr":
            self._row = []
            self._row_class = a.get("class")
        elif self._row is not None and tag in ("td", "th"):
            self._cell = {"text": "", "value": a.get("data-value"), "tag": tag}

    def handle_data(self, data):
        if self._cell is not None:
            self._cell["text"] += data

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append(self._cell)
            self._cell = None
        elif tag == "tr" and self._row is not None:
            if all(c["tag"] == "th" for c in self._row):
                self._table["header"] = [c["text"] for c in self._row]
            else:
                self._table["rows"].append(self._row)
                self._table["classes"].append(self._row_class)
            self._row = None
        elif tag == "table":
            self._table = None


def _tables(html: str) -> dict[str, dict]:
    p = _Tables()
    p.feed(html)
    return p.tables


@pytest.fixture(scope="module")
def reports(tmp_path_factory) -> dict[str, tuple[Path, str]]:
    out = tmp_path_factory.mktemp("reports")
    rendered = {}
    for name in ("tiny_pareto", "tiny_step"):
        path = write_report(DATA / name, out / f"{name}.html")
        rendered[name] = (path, path.read_text(encoding="utf-8"))
    return rendered


def _images(html: str) -> list[bytes]:
    return [base64.b64decode(m) for m in re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', html)]


@pytest.mark.parametrize("name, n_figures", [("tiny_pareto", 3), ("tiny_step", 2)])
def test_report_is_self_contained_with_embedded_figures(reports, name, n_figures):
    _, html = reports[name]
    assert html.startswith("<!DOCTYPE html>")
    # pareto (multi-objective only), convergence, traces of the best trial
    assert html.count('src="data:image/png;base64,') == n_figures
    images = _images(html)
    assert len(images) == n_figures
    assert all(img.startswith(PNG_SIGNATURE) and len(img) > 5000 for img in images)
    # no external assets, no scripts
    assert not re.search(r'(src|href)="(https?:)?//', html)
    assert "<script" not in html and "<link" not in html
    for heading in (
        "Overview",
        "Study definition",
        "Best trials",
        "Convergence",
        "Traces of trial",
        "Certificates",
    ):
        assert f">{heading}" in html
    assert ("Pareto front</h2>" in html) == (name == "tiny_pareto")


@pytest.mark.parametrize("name", ["tiny_pareto", "tiny_step"])
def test_best_trials_table_equals_trials_csv(reports, name):
    _, html = reports[name]
    trials = pd.read_csv(DATA / name / "trials.csv").set_index("number")
    table = _tables(html)["best-trials-table"]
    header, rows = table["header"], table["rows"]
    assert header[0] == "trial"
    assert 0 < len(rows) <= TOP_N
    for row in rows:
        number = int(row[0]["text"])
        for col, cell in zip(header[1:], row[1:]):
            col = col.split(" [")[0]  # header "rmse_mean [N]" = column + unit
            expected = float(trials.loc[number, col])
            assert float(cell["value"]) == expected, (number, col)  # exact, from trials.csv
            assert float(cell["text"]) == pytest.approx(expected, rel=5e-6), (number, col)  # shown, 6 digits
    numbers = [int(r[0]["text"]) for r in rows]
    best = yaml.safe_load((DATA / name / "best.yaml").read_text())["provenance"]["trial"]
    chosen = [n for n, cls in zip(numbers, table["classes"]) if cls == "chosen"]
    assert chosen == [best]
    feasible = trials[trials.feasible]
    objective = header[1].split(" [")[0]
    if name == "tiny_step":  # single objective: the TOP_N lowest feasible values, in order
        assert numbers == list(feasible.sort_values(objective).index[:TOP_N])
    else:  # multi-objective: spread along the front (pareto.csv), both ends, sorted
        front = pd.read_csv(DATA / name / "pareto.csv")
        assert set(numbers) <= set(front.number)
        values = [trials.loc[n, objective] for n in numbers]
        assert np.all(np.diff(values) >= 0)
        assert values[0] == front[objective].min() and values[-1] == front[objective].max()
        assert len(rows) == min(TOP_N, len(front))


def test_per_scenario_table_and_certificates(reports):
    _, html = reports["tiny_pareto"]
    trials = pd.read_csv(DATA / "tiny_pareto" / "trials.csv").set_index("number")
    doc = yaml.safe_load((DATA / "tiny_pareto" / "best.yaml").read_text())
    best = doc["provenance"]["trial"]
    table = _tables(html)["per-scenario-table"]
    for row in table["rows"]:
        scenario = row[0]["text"]
        for metric, cell in zip(table["header"][1:], row[1:]):
            assert float(cell["value"]) == float(trials.loc[best, f"{metric}@{scenario}"])
    # certificates from best.yaml
    assert ">Certificates</h2>" in html
    certs = doc["certificates"]
    rho = certs["sampled_data"]["spectral_radius_max"]
    assert f'data-value="{float(rho)!r}"' in html
    assert ">q_margin_lmi</h4>" in html
    assert ("No violations." in html) == (not certs["violations"])


def test_default_output_path_and_comparison_folder(tmp_path):
    shutil.copytree(DATA / "tiny_step", tmp_path / "tiny_step")
    path = write_report(tmp_path / "tiny_step")
    assert path == tmp_path / "tiny_step" / "report.html" and path.is_file()
    # a comparison folder: comparison table + one section per controller
    comp = write_report(DATA / "tiny_compare", tmp_path / "compare.html").read_text(encoding="utf-8")
    table = _tables(comp)["comparison-table"]
    csv = pd.read_csv(DATA / "tiny_compare" / "comparison.csv")
    assert len(table["rows"]) == len(csv)
    rmse_col = table["header"].index("RMSE [N]")
    assert [float(r[rmse_col]["value"]) for r in table["rows"]] == list(csv.rmse_N)
    for ctrl in ("pi", "abc", "rasmc"):
        assert f'id="{ctrl}-best-trials-table"' in comp
    assert comp.count('src="data:image/png;base64,') == 3 * 2


def test_report_json_names_the_file_and_its_hash(tmp_path):
    import hashlib
    import json

    from click.testing import CliRunner

    from ehfls_tune.cli import main

    shutil.copytree(DATA / "tiny_step", tmp_path / "tiny_step")
    out = tmp_path / "r.html"
    res = CliRunner().invoke(main, ["report", str(tmp_path / "tiny_step"), "-o", str(out), "--json"])
    assert res.exit_code == 0, res.output
    js = json.loads(res.stdout)
    assert js["report"] == str(out) and js["sha256"] == hashlib.sha256(out.read_bytes()).hexdigest()


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (apt-get install -y chromium)")
def test_report_renders_in_headless_chromium(reports, tmp_path):
    """docs/report-browser-check.md: the page loads, has its headings, logs no console
    message, and its screenshot is not blank."""
    path, _ = reports["tiny_pareto"]
    base = [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--hide-scrollbars",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--enable-logging=stderr",
        "--v=0",
    ]
    url = path.resolve().as_uri()
    dom = subprocess.run(base + ["--dump-dom", url], capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr[-2000:]
    for heading in (
        "Study tiny_pareto",
        "Study definition",
        "Best trials",
        "Pareto front",
        "Convergence",
        "Certificates",
    ):
        assert heading in dom.stdout
    assert dom.stdout.count("data:image/png;base64,") == 3
    console = [line for line in dom.stderr.splitlines() if ":CONSOLE" in line]
    assert not console, console

    shot = tmp_path / "report.png"
    run = subprocess.run(
        base + ["--window-size=1200,2400", f"--screenshot={shot}", url],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0 and shot.is_file(), run.stderr[-2000:]
    import matplotlib.image as mpimg

    pixels = mpimg.imread(shot)[..., :3]
    assert pixels.shape[:2] == (2400, 1200)
    non_white = np.mean(pixels.min(axis=2) < 0.9)
    assert 0.02 < non_white < 0.9  # text, tables and figures drawn; not blank, not all dark
    assert pixels.std() > 0.05


def test_tables_fit_1400_px_wrapping_units_and_scrolling_in_their_box(reports):
    """Every table sits in its own horizontally scrolling box (never wider than the page);
    headers wrap, with the unit on a line of its own, so that a best-trials table of every
    ABC gain (9 gains, 2 objectives) is narrower than the 1100 px body of a 1400 px window
    (estimate: 8 px per character of the widest line of a column + 16 px padding)."""
    import re

    from ehfls_tune.app.html_report import _CSS, _fmt, _table
    from ehfls_tune.control import get_controller

    css = _CSS.replace("\n", "")
    assert "div.scroll{overflow-x:auto;max-width:100%}" in css
    assert re.search(r"th\{[^}]*white-space:normal", css) and "max-width:1100px" in css
    for _, html in reports.values():
        assert html.count("<table") == html.count('<div class="scroll"><table')
    header = ["trial", "rmse_mean [N]", "chattering_energy_worst [V²]"] + [
        f"{g.name} [{g.unit}]" for g in get_controller("abc").gains
    ]
    row = [
        1234,
        10.7211824,
        3.14159e3,
        150.123456,
        2.5e8,
        2.5e5,
        2.5123e-11,
        4e4,
        5.1234e-12,
        150.0,
        350.0,
        200.0,
    ]
    table = _table(header, [row] * 3)
    assert '<span class="unit">[1/s]</span>' in table
    widths = []
    for h, v in zip(header, row):
        name, _, unit = h.partition(" [")
        widths.append(8 * max(len(name), len(unit) + 1, len(_fmt(v))) + 16)
    assert sum(widths) <= 1100, widths
