"""`graspsim demo` end to end against its golden results (golden_demo.py regenerates)."""

import csv

import pytest
from golden_demo import COLUMNS, decisive_rows, read_golden

from graspsim.cli import main


# 45 physics trials and their plans: ~2 min alone, past the default 300 s limit on a loaded machine
@pytest.mark.timeout(900)
def test_demo_matches_its_golden_results(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path), "--quiet"]) == 0
    out = capsys.readouterr().out
    got = decisive_rows(tmp_path / "results.csv")
    golden = read_golden()
    assert len(got) == len(golden) == 45  # 15 recordings x 3 hands
    assert all(r["recognised"] == r["true_type"] == r["chosen"] for r in got)  # 100 %
    changed = [(g, r) for g, r in zip(golden, got, strict=True) if g != r]
    assert not changed, ("the demo's verdicts changed; if on purpose, run "
                         "`make golden` and commit the diff", changed[:5])
    # the printed summary agrees with the file it wrote
    rates = {h: sum(r["success"] == "True" for r in got if r["hand"] == h) / 15
             for h in ("human", "bh3", "sah")}
    summary = ", ".join(f"{h} {round(100 * v)} %" for h, v in rates.items())
    assert f"recognised correctly: 100 %   success: {summary}" in out
    assert "the glove's mapped grasps before refining: human" in out
    with open(tmp_path / "results.csv", newline="") as f:
        full = list(csv.DictReader(f))
    for row in full:  # a trial ran for every row, with a stated verdict
        assert int(row["steps"]) > 0
        assert (row["success"] == "True") == (row["reason"] == "")
        # the default grasp is the glove's: its mapped grasp was tried too, then refined
        assert row["plan_source"] == "glove" and row["mapped_success"] in ("True", "False")
        assert (row["mapped_success"] == "True") == (row["mapped_reason"] == "")
    assert set(COLUMNS) <= set(full[0])
    assert (tmp_path / "demo.rrd").stat().st_size > 100_000
