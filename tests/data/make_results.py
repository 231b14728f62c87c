"""Regenerate the small committed results folders the report / notebook tests read.

    python tests/data/make_results.py

Runs the tiny studies of ``tests/data/studies/`` into ``tests/data/results/`` and keeps
only what readers need (study.json, trials.csv, pareto.csv, best.yaml, summary.md,
comparison.csv/.md): the SQLite storage and the PNGs are deleted (the report and the
notebooks draw their own figures), so the folder stays small.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from ehfls_tune.app.run import run_study

HERE = Path(__file__).resolve().parent
STUDIES = ("tiny_pareto", "tiny_step", "tiny_compare")


def main() -> None:
    root = HERE / "results"
    for name in STUDIES:
        shutil.rmtree(root / name, ignore_errors=True)
        run_study(HERE / "studies" / f"{name}.yaml", results_root=root, progress=False)
    for p in sorted(root.rglob("*")):
        if p.is_file() and (p.suffix == ".png" or p.name.startswith("study.db")):
            p.unlink()
    total = sum(p.stat().st_size for p in root.rglob("*") if p.is_file())
    print(f"{root}: {total / 1e3:.0f} kB")


if __name__ == "__main__":
    main()
