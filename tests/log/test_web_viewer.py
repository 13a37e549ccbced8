"""The web viewer, looked at (slow, needs Debian's chromium): run `pytest -m browser`.

`graspsim run --source emulate --serve-web` on loopback, its printed URL opened in headless
Chromium while the session runs (bench/web_viewer.py), and the screenshot checked to hold
more than a blank page. Kept out of the default run by the `browser` marker.
"""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench" / "web_viewer.py"


@pytest.mark.browser
@pytest.mark.timeout(600)
@pytest.mark.skipif(not (shutil.which("chromium") or shutil.which("chromium-browser")),
                    reason="no chromium (apt-get install -y chromium)")
def test_headless_chromium_shows_the_live_session(tmp_path):
    shot = tmp_path / "web.png"
    done = subprocess.run([sys.executable, str(BENCH), "-o", str(shot), "--seconds", "60"],
                          capture_output=True, text=True, timeout=580)
    assert done.returncode == 0, done.stderr[-2000:]
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result["url"].startswith("http://127.0.0.1:")
    assert result["screenshot"] == str(shot) and shot.stat().st_size > 10_000
    assert result["non_background"] > 0.05  # the viewer drew panels, not a blank page
