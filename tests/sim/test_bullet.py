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
