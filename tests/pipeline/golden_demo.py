"""The demo's golden results: what `graspsim demo` must produce, grasp by grasp and hand by hand.

Regenerate after a deliberate change of behaviour (the diff of tests/pipeline/demo_golden.csv then
shows what changed):

    .venv/bin/python tests/pipeline/golden_demo.py        # or: make golden
"""

from __future__ import annotations

import csv
import sys
import tempfile
from pathlib import Path

GOLDEN = Path(__file__).parent / "demo_golden.csv"
#: the columns that decide: which grasp was recognised and what each hand's trial concluded
COLUMNS = ("grasp", "true_type", "recognised", "chosen", "hand", "object", "success", "reason")


def decisive_rows(results_csv: Path) -> list[dict[str, str]]:
    """The deciding columns of a demo's results.csv, with the recording named by file."""
    with open(results_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    return [{c: row[c] for c in COLUMNS} | {"recording": "/".join(Path(row["source"]).parts[-2:])}
            for row in rows]


def write_golden(rows: list[dict[str, str]], path: Path = GOLDEN) -> None:
    """Write the golden table."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=[*COLUMNS, "recording"])
        writer.writeheader()
        writer.writerows(rows)


def read_golden(path: Path = GOLDEN) -> list[dict[str, str]]:
    """Read the golden table."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main() -> int:
    """Run the demo with its defaults and write its deciding columns as the golden table."""
    from graspsim.cli import main as graspsim

    with tempfile.TemporaryDirectory() as tmp:
        code = graspsim(["demo", "--out", tmp, "--quiet"])
        if code:
            return code
        write_golden(decisive_rows(Path(tmp) / "results.csv"))
    print(f"wrote {GOLDEN}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
