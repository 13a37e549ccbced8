"""A pipeline session's .rrd read back: hands moving, joint angles, probabilities, results."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from graspsim.assets import data_dir
from graspsim.pipeline import SessionConfig
from graspsim.pipeline.runner import run_sources
from graspsim.pipeline.sources import replay_source

RECORDING = data_dir("recordings") / "synthetic" / "s04" / "power_02.csv"


@pytest.fixture(scope="module")
def session_rrd(tmp_path_factory):
    path = tmp_path_factory.mktemp("rrd") / "session.rrd"
    report = run_sources([replay_source(RECORDING)], SessionConfig(hands=("human", "bh3")),
                         "default", rrd=path, progress=False)
    return path, report


def _columns(path: Path) -> dict[str, list]:
    out: dict[str, list] = {}
    for chunk in RrdReader(path).stream().to_chunks():
        out.setdefault(chunk.entity_path.lstrip("/"), []).append(chunk.to_record_batch())
    return out


def _values(batches, column: str) -> np.ndarray:
    rows = []
    for b in batches:
        if column in b.schema.names:
            for cell in b.column(column).to_pylist():
                if cell is not None:
                    rows.extend(cell)
    return np.asarray(rows, dtype=float)


def test_file_is_complete_for_rerun(session_rrd):
    path, _ = session_rrd
    exe = Path(sys.executable).parent / "rerun"
    verify = subprocess.run([str(exe), "rrd", "verify", str(path)], capture_output=True)
    assert verify.returncode == 0, verify.stderr


def test_hands_have_geometry_and_move(session_rrd):
    path, report = session_rrd
    cols = _columns(path)
    for hand in ("human", "bh3"):
        visuals = [e for e in cols if e.startswith(f"world/{hand}/links/") and e.endswith("visual")]
        assert len(visuals) >= 5, hand
    tip = cols["world/bh3/links/index_distal"]
    xyz = _values(tip, "Transform3D:translation").reshape(-1, 3)
    # following the glove and then the trial (approach, lift): the fingertip travels
    assert len(xyz) > 100
    assert np.ptp(xyz[:, 2]) > 0.05
    assert report.events and report.events[0].outcomes


def test_joint_angles_probabilities_and_results_are_logged(session_rrd):
    path, report = session_rrd
    cols = _columns(path)
    human = _values(cols["joints/human/index.mcp"], "Scalars:scalars")
    robot = _values(cols["joints/bh3/index.proximal"], "Scalars:scalars")
    assert len(human) > 100 and np.ptp(human) > 0.3  # the human index flexes and relaxes
    assert len(robot) > 100 and np.ptp(robot) > 0.3
    power = _values(cols["classifier/power"], "Scalars:scalars")
    assert power.max() > 0.5 and np.all((power >= 0) & (power <= 1))
    success = _values(cols["results/bh3/success"], "Scalars:scalars")
    assert success.tolist() == [1.0 if report.events[0].success("bh3") else 0.0]
    lines = [str(t) for b in cols["log"] for t in b.column("TextLog:text").to_pylist() if t]
    assert any("recognised power" in line for line in lines)
    assert any("bh3: power on" in line for line in lines)
