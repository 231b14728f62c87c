"""No committed or exported file names a path of the machine it was made on (issue 23):
results, studies and the gain files under them hold relative paths only."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: an absolute POSIX path or a Windows drive path inside a text value
ABSOLUTE = re.compile(r"""(?:^|[\s"':=\[,(])(/(?:work|tmp|root|home|Users|private|var|mnt)/|[A-Za-z]:\\)""")


def test_committed_results_and_studies_hold_no_absolute_paths():
    offenders = []
    for folder in ("results", "studies"):
        for p in sorted((ROOT / folder).rglob("*")):
            if p.suffix not in (".yaml", ".yml", ".json", ".md", ".csv", ".m", ".h") or not p.is_file():
                continue
            for n, line in enumerate(p.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
                if ABSOLUTE.search(line):
                    offenders.append(f"{p.relative_to(ROOT)}:{n}: {line.strip()[:100]}")
    assert not offenders, "\n".join(offenders[:20])


def test_every_committed_results_file_is_at_most_2_mb():
    """Committed results stay small: no tracked file under results/ passes 2 MB
    (rasmc_pareto's trials.csv at 6000 trials was 2.9 MB; the study runs 4000)."""
    import subprocess

    tracked = subprocess.run(
        ["git", "ls-files", "results"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    assert tracked, "git ls-files found no committed results"
    big = {p: (ROOT / p).stat().st_size for p in tracked if (ROOT / p).stat().st_size > 2_000_000}
    assert not big, f"committed results over 2 MB: {big}"
