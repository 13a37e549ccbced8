import subprocess
import sys


def test_importing_and_connecting_prints_nothing():
    code = (
        "from graspsim.sim.bullet import connect_direct, pybullet as p\n"
        "c = connect_direct()\n"
        "print('ok', c)\n"
        "p.disconnect(c)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok 0"
    assert "pybullet" not in out.stderr


def test_b3warnings_reach_the_terminal_only_when_verbose(tmp_path):
    import os
    import subprocess
    import sys

    urdf = tmp_path / "no_inertial.urdf"
    urdf.write_text('<?xml version="1.0"?><robot name="r"><link name="a"><collision><geometry>'
                    '<box size="0.1 0.1 0.1"/></geometry></collision></link></robot>')
    code = ("from graspsim.sim.bullet import connect_direct, load_urdf; "
            f"c = connect_direct(); load_urdf({str(urdf)!r}, physicsClientId=c)")
    outputs = {}
    for verbose in ("", "1"):
        env = {**os.environ, "GRASPSIM_VERBOSE": verbose}
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              env=env, timeout=120)
        assert done.returncode == 0, done.stderr
        outputs[verbose] = done.stdout + done.stderr
    assert "b3Warning" not in outputs[""]
    assert "No inertial data for link" in outputs["1"]
