"""A results folder is one experiment, provably (issue 22, "Silently wrong or stale results").

Each test reproduces one listed defect: an edited input file, a part copied in from another
spec, a truncated or empty part, duplicate keys; each failed on the store before input
fingerprints and experiment hashes.
"""

import shutil

import pyarrow.parquet as pq
import pytest
from experiment_helpers import stable, write_spec
from store_helpers import hand_copy, parts, refusal, weaken

import graspsim
from graspsim.errors import GraspSimError
from graspsim.experiments.runner import run_experiment
from graspsim.experiments.spec import expand, load_experiment
from graspsim.experiments.store import read_results


def _run(path, out, **kw):
    return run_experiment(load_experiment(path), out, quiet=True, **kw)


# ---------------------------------------------------------------- an edited input file
def test_an_edited_hand_yaml_is_refused_naming_the_file(spec_file, tmp_path, capsys):
    hand = hand_copy(tmp_path)
    path = spec_file(hands=[str(hand)])
    out = tmp_path / "r"
    assert _run(path, out).ran == 2
    before = read_results(out)
    assert before["success"].all()
    weaken(hand)  # efforts / 1500: no grasp holds any more
    line = refusal(capsys, ["experiment", "run", str(path), "-o", str(out), "--quiet"])
    assert str(hand / "hand.yaml") in line and "2 stored trial(s)" in line
    assert "--rerun-changed" in line
    assert read_results(out).equals(before)  # nothing was touched
    assert not (out / ".lock").exists()


def test_rerun_changed_runs_exactly_the_changed_trials_and_says_so(spec_file, tmp_path):
    hand = hand_copy(tmp_path)
    one = spec_file(name="one", hands=[str(hand), "sah"])
    out = tmp_path / "r"
    _run(one, out)
    sah_parts = {p.name: pq.read_table(p) for p in parts(out)
                 if set(pq.read_table(p).column("hand").to_pylist()) == {"sah"}}
    weaken(hand)
    summary = _run(one, out, rerun_changed=True)
    assert (summary.ran, summary.changed, summary.skipped) == (2, 2, 2)
    assert "2 re-run because their inputs changed" in summary.text()
    assert str(hand / "hand.yaml") in summary.text()
    for name, table in sah_parts.items():  # the unchanged hand's trials were kept as they were
        assert pq.read_table(out / name).equals(table)
    rows = read_results(out)
    assert len(rows) == 4 and not rows[rows["hand"] == "bh3"]["success"].any()
    _run(one, tmp_path / "clean")
    assert stable(rows).equals(stable(read_results(tmp_path / "clean")))
    assert _run(one, out).ran == 0  # and the folder is now consistent


def test_an_edited_library_plan_is_refused_naming_the_plan(spec_file, tmp_path):
    hand = hand_copy(tmp_path)
    path = spec_file(hands=[str(hand)], plan="library", seeds=1)
    out = tmp_path / "r"
    _run(path, out)
    plan = hand / "plans" / "can_66__cylindrical.json"
    plan.write_text(plan.read_text().replace("{", "{\"note\": \"edited\", ", 1))
    with pytest.raises(GraspSimError, match=str(plan)):
        _run(path, out)
    plan.unlink()  # a plan that disappears changes the trial too (the rule plan runs)
    with pytest.raises(GraspSimError, match=str(plan)):
        _run(path, out)


def test_an_edited_object_file_is_refused_naming_it(spec_file, tmp_path):
    obj = tmp_path / "can"
    shutil.copytree(graspsim.assets.data_dir("objects") / "can_66", obj)
    path = spec_file(objects=[str(obj)], seeds=1)
    out = tmp_path / "r"
    _run(path, out)
    yaml = obj / "object.yaml"
    yaml.write_text(yaml.read_text().replace("mass:", "# heavier\nmass:"))
    with pytest.raises(GraspSimError, match=str(yaml)):
        _run(path, out)


def test_an_edited_collision_mesh_in_a_subfolder_is_refused_naming_it(spec_file, tmp_path):
    """The physics reads bottle_60's collision/part_00.obj: editing it changes the stored
    trials as much as editing object.yaml does."""
    obj = tmp_path / "bottle"
    shutil.copytree(graspsim.assets.data_dir("objects") / "bottle_60", obj)
    path = spec_file(objects=[str(obj)], seeds=1)
    out = tmp_path / "r"
    _run(path, out)
    mesh = obj / "collision" / "part_00.obj"
    mesh.write_text(mesh.read_text() + "# re-exported\n")
    with pytest.raises(GraspSimError, match=str(mesh)):
        _run(path, out)


def test_another_graspsim_version_is_refused(spec_file, tmp_path, monkeypatch):
    out = tmp_path / "r"
    _run(spec_file(seeds=1), out)
    monkeypatch.setattr(graspsim, "__version__", "99.0")
    with pytest.raises(GraspSimError, match="graspsim 0[^ ]* -> 99.0"):
        _run(spec_file(seeds=1), out)
    assert _run(spec_file(seeds=1), out, rerun_changed=True).changed == 1


# ---------------------------------------------------------------- a part of another spec
def test_a_part_copied_from_another_spec_is_refused_naming_it(spec_file, tmp_path, capsys):
    mine, other = tmp_path / "mine", tmp_path / "other"
    path = spec_file(seeds=2)
    _run(path, mine)
    # the same keys, another trial setting: rows that must never mix with ours
    (tmp_path / "o").mkdir()
    _run(write_spec(tmp_path / "o", seeds=2, trial={"accel": 200.0}), other)
    stray = mine / "part-000009-1.parquet"
    shutil.copy(parts(other)[0], stray)
    line = refusal(capsys, ["experiment", "run", str(path), "-o", str(mine), "--quiet"])
    assert str(stray) in line and "another experiment" in line
    line = refusal(capsys, ["experiment", "report", str(mine), "-o", str(tmp_path / "rep")])
    assert str(stray) in line
    stray.unlink()
    assert _run(path, mine).ran == 0 and len(read_results(mine)) == 2


def test_a_part_merged_with_another_experiments_rows_is_refused(spec_file, tmp_path, capsys):
    """Rows merged into one part with pyarrow (concat_tables keeps the first table's
    metadata: ours) still carry their own experiment hash: the part is refused, named."""
    import pyarrow as pa

    mine, other = tmp_path / "mine", tmp_path / "other"
    path = spec_file(seeds=2)
    _run(path, mine)
    (tmp_path / "o").mkdir()
    _run(write_spec(tmp_path / "o", seeds=2, trial={"accel": 200.0}), other)
    ours, theirs = pq.read_table(parts(mine)[0]), pq.read_table(parts(other)[0])
    merged = pa.concat_tables([ours.slice(0, 1), theirs.slice(1, 1)])
    assert merged.schema.metadata == ours.schema.metadata
    for part in parts(mine):
        part.unlink()
    stray = mine / "part-000009-1.parquet"
    pq.write_table(merged, stray)
    line = refusal(capsys, ["experiment", "run", str(path), "-o", str(mine), "--quiet"])
    assert str(stray) in line and "another experiment" in line
    line = refusal(capsys, ["experiment", "report", str(mine), "-o", str(tmp_path / "rep")])
    assert str(stray) in line


def test_a_part_with_keys_the_spec_does_not_list_is_refused(spec_file, tmp_path):
    out = tmp_path / "r"
    _run(spec_file(seeds=3), out)
    with pytest.raises(GraspSimError, match="does not list"):
        _run(spec_file(seeds=2), out)  # a shrunk spec: its folder holds a seed it lost


def test_a_foreign_parquet_file_and_an_old_folder_are_one_line(spec_file, tmp_path, capsys):
    out = tmp_path / "r"
    path = spec_file(seeds=1)
    _run(path, out)
    shutil.copy(parts(out)[0], out / "mine.parquet")
    line = refusal(capsys, ["experiment", "run", str(path), "-o", str(out), "--quiet"])
    assert "mine.parquet" in line
    (out / "mine.parquet").unlink()
    (out / "_experiment.json").write_text('{"name": "tiny", "spec_hash": "x"')  # truncated
    line = refusal(capsys, ["experiment", "run", str(path), "-o", str(out), "--quiet"])
    assert "_experiment.json" in line and "--force" in line


# ---------------------------------------------------------------- corrupt parts
@pytest.mark.parametrize("spoil", ["truncated", "empty", "not parquet"])
def test_a_corrupt_part_is_moved_aside_and_its_trials_run_again(spec_file, tmp_path, capsys,
                                                                spoil):
    out = tmp_path / "r"
    path = spec_file(seeds=3)
    _run(path, out, chunk_size=1)
    bad = parts(out)[1]
    data = bad.read_bytes()
    bad.write_bytes({"truncated": data[: len(data) // 2], "empty": b"",
                     "not parquet": b"key,hand\n1,2\n"}[spoil])
    line = refusal(capsys, ["experiment", "report", str(out), "-o", str(tmp_path / "rep")])
    assert str(bad) in line and "experiment run" in line
    summary = _run(path, out)
    assert (summary.ran, summary.skipped) == (1, 2)
    assert f"moved aside a corrupt part, {bad.name}" in summary.text()
    assert (out / f"_{bad.name}.corrupt").read_bytes() != data
    frame = read_results(out)
    assert sorted(frame["key"]) == sorted(k.id for k in expand(load_experiment(path)))
    _run(path, tmp_path / "clean")
    assert stable(frame).equals(stable(read_results(tmp_path / "clean")))


# ---------------------------------------------------------------- duplicate keys
def test_duplicate_keys_are_read_once_with_a_note_and_removed_by_run(spec_file, tmp_path):
    out = tmp_path / "r"
    path = spec_file(seeds=2)
    _run(path, out)
    shutil.copy(parts(out)[0], out / "part-000050-1.parquet")  # the same rows, twice
    notes = []
    frame = read_results(out, notes=notes)
    assert len(frame) == 2 and frame["key"].is_unique
    assert notes and "stored twice" in notes[0]
    summary = _run(path, out)
    assert summary.ran == 0 and "duplicate" in summary.text()
    keys = [k for p in parts(out) for k in pq.read_table(p).column("key").to_pylist()]
    assert sorted(keys) == sorted(set(keys)) and len(keys) == 2


def test_of_a_key_stored_ok_and_failed_the_ok_row_is_kept(spec_file, tmp_path):
    """A key stored twice, once failed (an earlier run's error) and once ok (its retry, the
    failed row not yet retired when the run was killed): a resume keeps the ok trial,
    whichever part is read first, and neither retries nor reruns it; read_results, before and
    after that resume, reads the ok copy (a report never counts the failed one)."""
    import pyarrow as pa

    out = tmp_path / "r"
    path = spec_file(seeds=1)
    _run(path, out)
    (good,) = parts(out)
    table = pq.read_table(good)
    status = table.schema.get_field_index("status")
    success = table.schema.get_field_index("success")
    failed = table.set_column(status, "status", pa.array(["failed"]))
    failed = failed.set_column(success, "success", pa.array([False]))
    pq.write_table(failed.replace_schema_metadata(table.schema.metadata),
                   out / "part-000000-1.parquet")  # read before the ok part
    notes = []
    before = read_results(out, notes=notes)
    assert len(before) == 1 and "stored twice" in notes[0]
    assert list(before["status"]) == ["ok"] and bool(before["success"].iloc[0])
    summary = _run(path, out)
    assert summary.ran == 0 and summary.retried == 0 and "duplicate" in summary.text()
    frame = read_results(out)
    assert list(frame["status"]) == ["ok"] and bool(frame["success"].iloc[0])


def test_a_stored_key_is_never_written_again(spec_file, tmp_path):
    from graspsim.experiments.runner import manifest
    from graspsim.experiments.store import ResultsStore, failed_row

    spec = load_experiment(spec_file(seeds=1))
    key = expand(spec)[0]
    ctx = {"experiment": spec.name, "spec_hash": spec.hash}
    with ResultsStore(tmp_path / "r", manifest(spec), ()).open() as store:
        assert store.commit([failed_row(key, 1, ctx, "x"), failed_row(key, 1, ctx, "y")])
        assert store.commit([failed_row(key, 1, ctx, "z")]) is None
    assert list(read_results(tmp_path / "r")["error"]) == ["x"]


# ---------------------------------------------------------------- failed rows
def test_failed_rows_are_retried_on_the_next_run_and_the_summary_says_so(spec_file, tmp_path,
                                                                         monkeypatch):
    import graspsim.sim.request as trial  # the door runs the protocol's run_trial

    original = trial.run_trial
    calls = {"n": 0}

    def flaky(world, grasp_type, plan, **kw):
        calls["n"] += 1
        if calls["n"] == 1:
            raise RuntimeError("solver exploded")
        return original(world, grasp_type, plan, **kw)

    monkeypatch.setattr(trial, "run_trial", flaky)
    out = tmp_path / "r"
    path = spec_file(seeds=2)
    first = _run(path, out, jobs=1)
    assert first.failed == 1 and "retried on the next run" in first.text()
    monkeypatch.setattr(trial, "run_trial", original)
    second = _run(path, out)
    assert (second.ran, second.retried, second.failed) == (1, 1, 0)
    assert "1 failed trial(s) of earlier runs retried" in second.text()
    assert (read_results(out)["status"] == "ok").all()


# ---------------------------------------------------------------- the folder itself
def test_an_empty_lock_left_by_a_killed_writer_is_taken_over(spec_file, tmp_path):
    import os

    out = tmp_path / "r"
    out.mkdir()
    (out / ".lock").write_text("")  # killed between creating the lock and writing its pid
    os.utime(out / ".lock", (1, 1))
    assert _run(spec_file(seeds=1), out).ran == 1 and not (out / ".lock").exists()


def test_an_output_that_is_a_file_is_one_line(spec_file, tmp_path, capsys):
    target = tmp_path / "results.txt"
    target.write_text("mine")
    line = refusal(capsys, ["experiment", "run", str(spec_file(seeds=1)), "-o", str(target)])
    assert str(target) in line and target.read_text() == "mine"
