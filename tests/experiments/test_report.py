"""The report: Wilson intervals, tables and plots from stored rows, failures re-run for rerun."""

import math

import pytest

from graspsim.errors import GraspSimError
from graspsim.experiments.report import wilson_interval, write_report
from graspsim.experiments.runner import manifest, run_experiment
from graspsim.experiments.spec import expand, load_experiment
from graspsim.experiments.store import ResultsStore, failed_row, key_columns, not_supported_row
from graspsim.seeds import trial_seed


def test_wilson_interval_known_values():
    # Wilson 95 % for 8/10 (e.g. Brown, Cai & DasGupta 2001): 0.490 .. 0.943
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == pytest.approx(1.0)
    assert wilson_interval(0, 10)[1] == pytest.approx(0.2775, abs=1e-4)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))
    # the interval always holds the observed rate (0/3 and 10/10 once fell a hair outside,
    # which made the bar plot's error bars negative)
    for n in range(1, 60):
        for k in range(n + 1):
            lo, hi = wilson_interval(k, n)
            assert 0.0 <= lo <= k / n <= hi <= 1.0, (k, n)


def _fake_results(folder, spec, outcomes):
    """Rows as a run stores them, with chosen verdicts (the report's logic, not physics)."""
    rows = []
    for key in expand(spec):
        seed = trial_seed(key)
        ctx = {"experiment": spec.name, "spec_hash": spec.hash}
        verdict = outcomes(key)
        if verdict == "not_supported":
            rows.append(not_supported_row(key, seed, ctx))
            continue
        if verdict == "error":
            rows.append(failed_row(key, seed, ctx, "RuntimeError: the world diverged"))
            continue
        rows.append({**key_columns(key, seed, ctx), "status": "ok", "success": verdict == "ok",
                     "reason": "" if verdict == "ok" else verdict, "epsilon": 0.05,
                     "force_closure": True, "steps": 600})
    with ResultsStore(folder, manifest(spec), tuple(spec.sweep)).open() as store:
        store.commit(rows)


def test_report_tables_plots_and_ranking(spec_file, tmp_path):
    spec = load_experiment(spec_file(hands=["bh3", "sah"], objects=["can_66", "handle_bar"],
                                     grasp_types="suited", seeds=10,
                                     sweep={"accel": [4.9, 9.81]}))

    def outcomes(key):
        if key.hand == "sah" and key.grasp_type == "hook":
            return "not_supported"
        if key.hand == "bh3":
            return "ok" if key.seed_index < 9 else "slipped_in_lift"
        return "ok" if key.seed_index < 3 else "lost_under_+x"

    _fake_results(tmp_path / "r", spec, outcomes)
    report = write_report(tmp_path / "r", tmp_path / "rep")
    md = (tmp_path / "rep" / "report.md").read_text()
    page = (tmp_path / "rep" / "report.html").read_text()
    for name in ("heatmap.png", "bars.png", "epsilon.png", "sweep_accel.png"):
        assert (tmp_path / "rep" / name).stat().st_size > 5000
        assert f"({name})" in md and f"src='{name}'" in page
    # bh3: 9 of 10 seeds x 2 accel x 3 (object, type) pairs; sah: 3 of 10 on the 2 can pairs
    assert report.by_hand_type["bh3"]["cylindrical"].successes == 18
    assert report.by_hand_type["bh3"]["cylindrical"].n == 20
    assert report.by_hand_type["sah"]["hook"].n == 0
    assert "not supported" in md
    assert [h for h, _ in report.ranking] == ["bh3", "sah"]
    assert report.ranking[1][1].successes == 12 and report.ranking[1][1].n == 40
    assert "non-overlapping" in md
    # failure reasons, columns lost_under_+x then slipped_in_lift
    assert "| bh3 | 0 | 6 |" in md and "| sah | 28 | 0 |" in md
    for cell in ("90 % [70, 97] n=20", "30 % [18, 45] n=40"):
        assert cell in md and cell in page
    with pytest.raises(GraspSimError, match="--force"):
        write_report(tmp_path / "r", tmp_path / "rep")
    write_report(tmp_path / "r", tmp_path / "rep", force=True)


def test_failed_rows_stay_out_of_the_rates_and_overlapping_ranks_are_said(spec_file, tmp_path):
    """A trial that raised is not a grasp that slipped: 6 held, 2 slipped and 2 errors is
    6/8 (75 %), not 6/10; the two hands' intervals overlap, and the report says so."""
    spec = load_experiment(spec_file(hands=["bh3", "sah"], seeds=10))

    def outcomes(key):
        if key.hand == "bh3":
            return ("ok",) * 6 + ("error", "error") + ("slipped_in_lift",) * 2
        return ("ok",) * 5 + ("slipped_in_lift",) * 5

    _fake_results(tmp_path / "r", spec, lambda k: outcomes(k)[k.seed_index])
    report = write_report(tmp_path / "r", tmp_path / "rep")
    md = (tmp_path / "rep" / "report.md").read_text()
    bh3, sah = report.by_hand_type["bh3"]["cylindrical"], report.by_hand_type["sah"]["cylindrical"]
    assert (bh3.successes, bh3.n, sah.successes, sah.n) == (6, 8, 5, 10)
    lo, hi = wilson_interval(6, 8)
    assert f"75 % [{100 * lo:.0f}, {100 * hi:.0f}] n=8" in md and "50 % [" in md
    assert "2 failed with an error" in md
    assert [h for h, _ in report.ranking] == ["bh3", "sah"]
    assert "intervals overlap" in md and "non-overlapping" not in md


def test_rrd_failures_rerun_the_stored_failure(spec_file, tmp_path):
    spec = load_experiment(spec_file(seeds=2, trial={"max_displacement": 0.0001}))
    run_experiment(spec, tmp_path / "r", quiet=True)
    report = write_report(tmp_path / "r", tmp_path / "rep", rrd_failures=1)
    assert len(report.failures) == 1
    failure = report.failures[0]
    assert failure["reproduced"] and failure["stored_reason"] == "slipped_in_lift"
    assert (tmp_path / "rep" / "failures").is_dir()
    from pathlib import Path

    assert Path(failure["rrd"]).stat().st_size > 10_000


def test_report_of_a_missing_folder_names_it(tmp_path):
    with pytest.raises(GraspSimError, match="not a results folder"):
        write_report(tmp_path / "nothing", tmp_path / "rep")


def test_readme_table_is_the_shipped_reports_table():
    """The README's hand-comparison table is copied from the produced report, not retyped."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    readme = (root / "README.md").read_text()
    start = readme.index("<!-- experiment-table")
    block = readme[start:readme.index("<!-- /experiment-table -->")]
    table = [line for line in block.splitlines() if line.startswith("|")]
    report = (root / "docs" / "experiments" / "hands" / "report.md").read_text()
    section = report[report.index("## Success per hand and grasp type"):]
    section = section[:section.index("\n## ", 3)]
    assert table == [line for line in section.splitlines() if line.startswith("|")]
    assert (root / "docs" / "experiments" / "hands" / "heatmap.png").is_file()
