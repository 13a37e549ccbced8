"""Live viewing: a session streamed over gRPC on loopback arrives whole, and the .rrd written
beside the stream is the same file it would be alone; bad URLs and ports are one-line errors.

Only loopback addresses (127.0.0.1) are used.
"""

import signal
import socket
import subprocess
import time
import urllib.request
from collections import Counter
from pathlib import Path

import pytest
from rerun.chunk import RrdReader

from graspsim.cli import main
from graspsim.errors import GraspSimError
from graspsim.log.live import (
    LiveTarget,
    check_port,
    free_port,
    parse_grpc_url,
    rerun_executable,
    web_viewer_url,
)

RECORDING = "recordings/demo/demo02/chuck_01.csv"


def rows_per_entity(path: Path) -> Counter:
    """entity path -> rows logged to it (the data recording, not the blueprint)."""
    reader = RrdReader(str(path))
    stores = [s for s in reader.recordings() if "blueprint" not in str(s).lower()] \
        if hasattr(reader, "recordings") else None
    stream = reader.stream(store=stores[0]) if stores else reader.stream()
    out: Counter = Counter()
    for chunk in stream.to_chunks():
        out[str(chunk.entity_path)] += chunk.to_record_batch().num_rows
    return out


def wait_for_port(port: int, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    """Poll until something listens on ``port`` (the deadline only guards against a hang)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.stderr.read().decode(errors="replace")
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.1)
    raise AssertionError(f"nothing listens on 127.0.0.1:{port}")


@pytest.fixture()
def receiver(tmp_path):
    """A headless `rerun` gRPC server on loopback saving what it receives to a file."""
    port = free_port()
    out = tmp_path / "received.rrd"
    proc = subprocess.Popen([rerun_executable(), "--bind", "127.0.0.1", "--port", str(port),
                             "--save", str(out)], stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        wait_for_port(port, proc)
        yield f"rerun+http://127.0.0.1:{port}/proxy", out, proc
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def stop(proc: subprocess.Popen) -> None:
    """Ctrl-C the receiver: it finishes its file and exits."""
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=120)  # a hang guard: a loaded machine may take long to write
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def test_a_session_streamed_over_grpc_arrives_whole_and_the_rrd_is_unchanged(
        receiver, tmp_path, capsys):
    url, received, proc = receiver
    streamed_rrd, alone_rrd = tmp_path / "streamed.rrd", tmp_path / "alone.rrd"
    args = ["run", "--source", f"replay:{RECORDING}", "--hands", "human,bh3", "--quiet"]
    assert main([*args, "--rrd", str(streamed_rrd), "--connect", url]) == 0
    assert f"live: streaming to {url}" in capsys.readouterr().err
    stop(proc)
    assert main([*args, "--rrd", str(alone_rrd)]) == 0

    got, file_rows, alone_rows = (rows_per_entity(p) for p in
                                  (received, streamed_rrd, alone_rrd))
    # the viewer got every entity of the file with every row ...
    for entity in ("/world/bh3/links/palm", "/world/human/links/index_middle",
                   "/joints/bh3/thumb.proximal", "/classifier/chuck", "/log",
                   "/world/bh3/object", "/results/bh3/success"):
        assert any(e == entity or e.startswith(entity) for e in file_rows), entity
    data = {e: n for e, n in file_rows.items() if not e.startswith("/__")}
    assert len(data) > 50
    assert {e: got[e] for e in data} == data
    # ... and the file written next to the stream holds what it holds without one
    assert {e: n for e, n in alone_rows.items() if not e.startswith("/__")} == data
    verify = subprocess.run([rerun_executable(), "rrd", "verify", str(streamed_rrd)],
                            capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr


def test_serve_web_prints_a_loopback_url_that_serves_the_viewer(tmp_path, capsys):
    web, grpc = free_port(), free_port()
    rrd = tmp_path / "s.rrd"
    assert main(["run", "--source", f"replay:{RECORDING}", "--hands", "bh3", "--quiet",
                 "--serve-web", str(web), "--grpc-port", str(grpc), "--linger", "0",
                 "--rrd", str(rrd)]) == 0
    err = capsys.readouterr().err
    url = web_viewer_url(web, f"rerun+http://127.0.0.1:{grpc}/proxy")
    assert f"live: rerun web viewer at {url}" in err
    assert url.startswith(f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A")
    assert rows_per_entity(rrd)["/joints/bh3/thumb.proximal"] > 100
    # the server is stopped with the command
    with pytest.raises(OSError), socket.create_connection(("127.0.0.1", web), timeout=0.5):
        pass


def test_the_web_viewer_page_is_served_while_the_session_runs(tmp_path):
    from graspsim.log.live import start_web_server

    web, grpc = free_port(), free_port()
    proc = start_web_server(grpc, web)
    try:
        with urllib.request.urlopen(f"http://127.0.0.1:{web}/", timeout=10) as page:
            assert page.status == 200
            assert b"<html" in page.read(4096).lower()
    finally:
        proc.terminate()
        proc.wait(timeout=10)


@pytest.mark.parametrize("flags, message", [
    (["--connect", "rerun+http://127.0.0.1:{closed}/proxy"], "no rerun viewer or server answers"),
    (["--connect", "http://127.0.0.1:9876/proxy"], "not a rerun gRPC URL"),
    (["--connect", "rerun+http://127.0.0.1:9876/other"], "the path must be /proxy"),
    (["--serve-web", "99999"], "--serve-web: 99999 is not a TCP port"),
    (["--serve-web", "web"], "--serve-web: 'web' is not a TCP port"),
    (["--serve-web", "{busy}"], "cannot listen on 127.0.0.1:"),
    (["--view", "--grpc-port", "0"], "--grpc-port: 0 is not a TCP port"),
])
def test_bad_live_flags_are_one_line_errors(flags, message, capsys, tmp_path):
    closed = free_port()  # nothing listens there
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        flags = [f.format(closed=closed, busy=busy.getsockname()[1]) for f in flags]
        code = main(["run", "--source", f"replay:{RECORDING}", "--hands", "bh3", "--quiet",
                     "--rrd", str(tmp_path / "x.rrd"), *flags])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err
    assert err.count("\n") <= 2 and "Traceback" not in err  # one line (+ a --view note)


def test_view_without_a_display_falls_back_to_the_web_viewer(monkeypatch, tmp_path, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    web_default = free_port()
    monkeypatch.setattr("graspsim.log.live.DEFAULT_WEB_PORT", web_default)
    assert main(["trial", "--hand", "bh3", "--object", "can_66", "--grasp", "cylindrical",
                 "--view", "--grpc-port", str(free_port()), "--linger", "0"]) == 0
    err = capsys.readouterr().err
    assert "no display" in err and "serving the web viewer instead" in err
    assert f"live: rerun web viewer at http://127.0.0.1:{web_default}/" in err


def test_url_and_port_checks():
    assert parse_grpc_url("rerun+http://127.0.0.1:9876/proxy") == ("127.0.0.1", 9876)
    assert parse_grpc_url("rerun+https://lab.example/proxy") == ("lab.example", 443)
    assert check_port(9090) == 9090
    for bad in (0, 65536, -1, True, "9090"):
        with pytest.raises(GraspSimError):
            check_port(bad)
    with pytest.raises(GraspSimError, match="mode"):
        LiveTarget("telepathy")
    with pytest.raises(GraspSimError, match="not a rerun gRPC URL"):
        LiveTarget("connect", url="ftp://x/proxy")
