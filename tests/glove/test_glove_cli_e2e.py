"""End to end in separate processes: `graspsim glove emulate` + `graspsim glove record`."""

import subprocess
import sys
from pathlib import Path

from graspsim.glove.recording_io import read_recording

GRASPSIM = [sys.executable, "-m", "graspsim"]


def test_emulate_and_record_500_frames(tmp_path):
    emu = subprocess.Popen([*GRASPSIM, "glove", "emulate", "--rate", "500", "--sensors", "18",
                            "--seed", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    try:
        port = emu.stdout.readline().strip()
        assert Path(port).exists(), port
        out = tmp_path / "s.csv"
        done = subprocess.run([*GRASPSIM, "glove", "record", "--port", port, "--frames", "500",
                               "-o", str(out)], capture_output=True, text=True, timeout=60)
        assert done.returncode == 0, done.stderr
        rec = read_recording(out)
        assert len(rec) == 500 and len(rec.channels) == 18
        assert rec.values.min() >= 1 and rec.values.max() <= 254
    finally:
        emu.terminate()
        emu.wait(timeout=10)
    assert emu.returncode == 0
    assert "sent" in emu.stderr.read()


def test_record_on_missing_port_is_one_line_error(tmp_path, capsys):
    from graspsim.cli import main

    code = main(["glove", "record", "--port", str(tmp_path / "nope"), "--frames", "5",
                 "-o", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "cannot open serial port" in err
