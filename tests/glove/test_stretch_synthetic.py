"""Synthetic stretch-glove subjects: determinism, session structure, physics of the signal."""

import numpy as np

from graspsim.glove import stretch_synthetic as ss
from graspsim.glove.recording_io import read_recording
from graspsim.types import STRETCH9_CHANNELS


def test_same_seed_same_subjects_and_sessions():
    a = ss.make_stretch_subjects(3, np.random.default_rng(7))
    b = ss.make_stretch_subjects(3, np.random.default_rng(7))
    assert all(np.array_equal(x.bones, y.bones) and x.alpha_abd == y.alpha_abd
               for x, y in zip(a, b, strict=True))
    ra, qa = ss.session_with_truth(a[0], np.random.default_rng(1), free_s=5)
    rb, qb = ss.session_with_truth(b[0], np.random.default_rng(1), free_s=5)
    assert np.array_equal(ra.values, rb.values) and np.array_equal(qa, qb)
    rc, _ = ss.session_with_truth(a[0], np.random.default_rng(2), free_s=5)
    assert not np.array_equal(ra.values, rc.values)


def test_session_layout_labels_and_lengths():
    s = ss.make_stretch_subject("x", np.random.default_rng(0))
    rec, q = ss.session_with_truth(s, np.random.default_rng(0), donnings=5, cycles=2, free_s=10)
    assert rec.channels == STRETCH9_CHANNELS and q.shape == (len(rec), 10)
    labels = np.asarray(rec.labels)
    assert (labels == "worn").sum() == 6 * 120 and (labels == "rest").sum() == 5 * 60
    assert set(ss.REFINEMENT_POSES) <= set(labels)
    assert (labels == "free").sum() == 600
    assert np.all(rec.values == np.rint(rec.values)) and rec.values.max() < 65535


def test_bigger_bones_stretch_the_sensors_more_and_response_is_hyperlinear():
    rng = np.random.default_rng(0)
    s = ss.make_stretch_subject("x", rng)
    big = ss.StretchSubject(**{**s.__dict__, "bones": s.bones * 1.1})
    zero = np.zeros((400, 10))
    assert np.all(ss.sensor_counts(big, zero, rng).mean(0) > ss.sensor_counts(s, zero, rng).mean(0))
    q = np.zeros((3, 10))
    q[1, 4], q[2, 4] = 0.6, 1.2  # index MCP flexion, half and full
    c = ss.sensor_counts(s, np.repeat(q, 300, axis=0), np.random.default_rng(1)).reshape(3, 300, 9)
    m = c[:, :, 5].mean(axis=1)  # the index MCP trace
    assert m[2] - m[1] > m[1] - m[0] > 0  # convex: hyperlinear
    rest = ss.sensor_counts(s, zero, rng, worn=False).mean(0)
    assert np.allclose(rest, s.offset, atol=5)


def test_one_command_writes_the_set(tmp_path):
    info = ss.write_stretch_set(tmp_path, n_subjects=2, seed=3, free_s=2.0)
    assert info["files"] == 10
    rec = read_recording(tmp_path / "p01_session.csv")
    assert rec.layout == "stretch9" and rec.labels is not None and len(rec) > 1000


def test_third_party_stretch_log_through_a_column_map(tmp_path):
    # a firmware log: millisecond ticks, nine counts, a battery column; read with layout stretch9
    rows = ["ms,a0,a1,a2,a3,a4,a5,a6,a7,a8,batt"]
    rows += [f"{i * 17},{','.join(str(4000 + 10 * i + c) for c in range(9))},3.7"
             for i in range(30)]
    (tmp_path / "log.csv").write_text("\n".join(rows) + "\n")
    (tmp_path / "log.yaml").write_text(
        "delimiter: ','\nheader: true\ntime: {column: ms, ticks_hz: 1000}\nlayout: stretch9\n"
        "channels: [a0, a1, a2, a3, a4, a5, a6, a7, a8]\nunits: raw\nignore: [batt]\n")
    rec = read_recording(tmp_path / "log.csv", column_map=tmp_path / "log.yaml")
    assert rec.channels == STRETCH9_CHANNELS and rec.layout == "stretch9"
    assert rec.values[2, 4] == 4024 and abs(rec.times[1] - 0.017) < 1e-9
