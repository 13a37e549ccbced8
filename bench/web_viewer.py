"""The web viewer, looked at: `graspsim run --source emulate --serve-web` in headless Chromium.

Starts a live session from the emulated glove with ``--serve-web`` (everything on
127.0.0.1), reads the URL it prints, opens it in headless Chromium (Debian's ``chromium``
package; software rendering) while the session runs, and saves a screenshot. Slow (a minute
or two) and needs Chromium, so it is not part of ``make test``; the marked test
``tests/log/test_web_viewer.py`` (``pytest -m browser``) runs it.

Run: .venv/bin/python bench/web_viewer.py [-o shot.png] [--seconds 60]
Prints what it did, then one JSON line (url, screenshot, its size and how much of it is not
the page background).
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np

from graspsim.log.live import free_port

CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync",
                  # WebGL on the CPU (the viewer needs WebGL or WebGPU)
                  "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
                  "--hide-scrollbars")


def chromium() -> str | None:
    """The Chromium executable (None when not installed)."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


def start_session(seconds: float, web: int, grpc: int, rrd: Path) -> tuple:
    """`graspsim run --source emulate --serve-web` as a child; returns (process, URL)."""
    cmd = [sys.executable, "-m", "graspsim", "run", "--source", "emulate", "--hands",
           "human,bh3,sah", "--seconds", str(seconds), "--serve-web", str(web),
           "--grpc-port", str(grpc), "--linger", "120", "--rrd", str(rrd), "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        if not line and proc.poll() is not None:
            raise SystemExit(f"the session ended before printing a URL (exit {proc.returncode})")
        if "web viewer at " in line:
            return proc, line.strip().split("web viewer at ", 1)[1]
    proc.kill()
    raise SystemExit("no URL printed within 120 s")


class DevTools:
    """Just enough of the Chrome DevTools protocol (one websocket, stdlib only) to screenshot."""

    def __init__(self, port: int, timeout: float = 60.0):
        deadline = time.monotonic() + timeout
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=2) as r:
                    pages = [t for t in json.load(r) if t.get("type") == "page"]
                if pages:
                    break
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise SystemExit(f"chromium's DevTools did not answer on 127.0.0.1:{port}")
            time.sleep(0.5)
        path = "/" + pages[0]["webSocketDebuggerUrl"].split("/", 3)[3]
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=300)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
                           "Upgrade: websocket\r\nConnection: Upgrade\r\n"
                           f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
                           ).encode())
        head = b""
        while b"\r\n\r\n" not in head:
            head += self.sock.recv(1)
        if b" 101 " not in head.split(b"\r\n", 1)[0]:
            raise SystemExit(f"DevTools websocket refused: {head[:80]!r}")
        self._id = 0

    def call(self, method: str, **params) -> dict:
        """Send one command and return its result."""
        self._id += 1
        payload = json.dumps({"id": self._id, "method": method, "params": params}).encode()
        mask = os.urandom(4)
        n = len(payload)
        header = bytes([0x81]) + (bytes([0x80 | n]) if n < 126 else
                                  bytes([0x80 | 126]) + struct.pack(">H", n))
        self.sock.sendall(header + mask + bytes(b ^ mask[k % 4] for k, b in enumerate(payload)))
        while True:
            message = json.loads(self._frame())
            if message.get("id") == self._id:
                if "error" in message:
                    raise SystemExit(f"DevTools {method}: {message['error']}")
                return message.get("result", {})

    def _frame(self) -> bytes:
        data = b""
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._read(8))[0]
            data += self._read(n)
            if b0 & 0x80:  # FIN
                return data

    def _read(self, n: int) -> bytes:
        out = b""
        while len(out) < n:
            chunk = self.sock.recv(n - len(out))
            if not chunk:
                raise SystemExit("DevTools closed the websocket")
            out += chunk
        return out

    def close(self) -> None:
        """Close the websocket."""
        self.sock.close()


def screenshot(url: str, out: Path, width: int, height: int, wait_s: float) -> float:
    """Open ``url`` in headless Chromium and screenshot it ``wait_s`` later; seconds taken."""
    t0 = time.perf_counter()
    port = free_port()
    with tempfile.TemporaryDirectory() as profile:
        cmd = [chromium(), *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
               f"--window-size={width},{height}", f"--remote-debugging-port={port}",
               "--remote-debugging-address=127.0.0.1", url]
        browser = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            tools = DevTools(port)
            time.sleep(wait_s)  # the wasm viewer loads, connects and draws (software GL: slow)
            shot = tools.call("Page.captureScreenshot", format="png")
            out.write_bytes(base64.b64decode(shot["data"]))
            tools.close()
        finally:
            browser.terminate()
            try:
                browser.wait(timeout=20)
            except subprocess.TimeoutExpired:
                browser.kill()
    return time.perf_counter() - t0


def describe(path: Path) -> dict:
    """Size of the screenshot and the share of pixels unlike its most common colour."""
    import cv2

    img = cv2.imread(str(path))
    if img is None:
        return {"screenshot": None}
    flat = img.reshape(-1, 3).astype(int)
    colours, counts = np.unique(flat // 8, axis=0, return_counts=True)
    background = colours[counts.argmax()]
    busy = float(np.mean(np.abs(flat // 8 - background).sum(axis=1) > 2))
    return {"screenshot": str(path), "width": img.shape[1], "height": img.shape[0],
            "non_background": round(busy, 4)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-o", "--output", default="web_viewer.png", help="screenshot PNG")
    parser.add_argument("--seconds", type=float, default=120.0, help="emulated session length")
    parser.add_argument("--after", type=float, default=10.0,
                        help="seconds of session before Chromium opens the page")
    parser.add_argument("--wait", type=float, default=50.0,
                        help="seconds the viewer gets to load and draw before the screenshot")
    parser.add_argument("--size", default="1400x900", help="window size WxH")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.lower().split("x"))
    if chromium() is None:  # `make bench` goes on without it
        print("no chromium (apt-get install -y chromium): skipped")
        print(json.dumps({"skipped": "no chromium"}))
        return
    out = Path(args.output).resolve()
    out.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        proc, url = start_session(args.seconds, free_port(), free_port(), Path(tmp) / "s.rrd")
        try:
            print(f"session: {url}")
            time.sleep(args.after)
            took = screenshot(url, out, width, height, args.wait)
            print(f"chromium: {took:.1f} s for the screenshot {out}")
        finally:
            proc.send_signal(signal.SIGINT)  # the session stops its web-viewer server
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
    print(json.dumps({"url": url, **describe(out)}))


if __name__ == "__main__":
    main()
