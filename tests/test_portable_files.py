"""No committed or exported file names a path of the machine it was made on (issue 23):
results, studies and the gain files under them hold relative paths only."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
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
