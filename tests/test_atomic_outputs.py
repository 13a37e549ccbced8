"""``.npz`` (and model) outputs are written beside the target and renamed when complete."""

from __future__ import annotations

import numpy as np
import pytest

from graspsim.glove.recording_io import read_recording, write_recording
from graspsim.safety import atomic_output
from graspsim.types import CYBERGLOVE22_CHANNELS, Recording


def _rec(n: int, seed: int = 0) -> Recording:
    rng = np.random.default_rng(seed)
    return Recording(np.arange(n) / 100.0, rng.integers(1, 255, (n, 22)).astype(float),
                     CYBERGLOVE22_CHANNELS, "raw", "cyberglove22", 100.0)


def _fail_after(monkeypatch, calls: int) -> None:
    """Make numpy's array writer die (after writing some bytes) on its ``calls``-th array."""
    real = np.lib.format.write_array
    count = {"n": 0}

    def dying(fp, array, *args, **kwargs):
        count["n"] += 1
        if count["n"] >= calls:
            fp.write(b"\x93NUMPY partial")
            raise OSError(28, "No space left on device")
        return real(fp, array, *args, **kwargs)

    monkeypatch.setattr(np.lib.format, "write_array", dying)


@pytest.mark.parametrize("calls", [1, 2, 3])
def test_failed_npz_write_leaves_the_old_file(tmp_path, monkeypatch, calls):
    path = write_recording(_rec(30), tmp_path / "r.npz")
    before = path.read_bytes()
    _fail_after(monkeypatch, calls)
    with pytest.raises(OSError, match="No space"):
        write_recording(_rec(50, seed=1), path)
    assert path.read_bytes() == before and len(read_recording(path)) == 30
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.npz"]


def test_failed_npz_write_leaves_no_file(tmp_path, monkeypatch):
    _fail_after(monkeypatch, 2)
    with pytest.raises(OSError):
        write_recording(_rec(30), tmp_path / "new.npz")
    assert list(tmp_path.iterdir()) == []


def test_interrupt_mid_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "out.npz"
    with pytest.raises(KeyboardInterrupt), atomic_output(target) as tmp:
        assert tmp.parent == target.parent and tmp.suffix == ".npz" and tmp != target
        tmp.write_bytes(b"PK\x03\x04 half a zip")
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def test_complete_write_replaces_the_file(tmp_path):
    path = write_recording(_rec(30), tmp_path / "r.npz")
    write_recording(_rec(50, seed=1), path)
    assert len(read_recording(path)) == 50
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.npz"]


def test_classifier_params_written_atomically(tmp_path, monkeypatch):
    from graspsim.classify import store

    arrays = {"a": np.arange(5.0), "b": np.ones((2, 2))}
    store._write_npz(tmp_path / "params.npz", arrays)
    before = (tmp_path / "params.npz").read_bytes()
    _fail_after(monkeypatch, 2)
    with pytest.raises(OSError):
        store._write_npz(tmp_path / "params.npz", {"a": np.zeros(3), "b": np.zeros(3)})
    assert (tmp_path / "params.npz").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["params.npz"]
