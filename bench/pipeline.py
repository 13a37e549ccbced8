"""Pipeline benchmark: glove bytes -> robot joint targets latency, live real-time factor with
three hands and logging at 240 Hz, rerun logging overhead, live streaming, demo wall time.

Run: .venv/bin/python bench/pipeline.py [--skip-demo] [--skip-stream]
(prints figures, then one JSON line)
Goals (issue 6): latency p99 <= 200 us; real-time factor >= 3; logging overhead <= 1.15.
Goal (issue 16): the real-time factor while also streaming live (to a `rerun` process saving
the stream, as `--connect`; to rerun's web-viewer server, as `--serve-web`) >= 0.95 of the
file-only figure. Every receiver listens on 127.0.0.1.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from graspsim.classify.store import load_model
from graspsim.estimate import HumanPoseCompleter
from graspsim.glove.protocol import RecordParser, encode_records
from graspsim.glove.synthetic import make_subject, synthesize_subject_set
from graspsim.pipeline import Session, SessionConfig, build_mappings
from graspsim.types import GloveFrame

HANDS = ("human", "bh3", "sah")


def synthetic_stream(rate_hz: float, seed: int = 7):
    """Raw frames of one synthetic subject doing every grasp type once, and its calibration."""
    rng = np.random.default_rng(seed)
    subject = make_subject("bench", rng)
    recs = synthesize_subject_set(subject, 1, rng, rate_hz=rate_hz)
    return np.vstack([r.values for r in recs]), recs[0].channels, subject.sensor.true_calibration()


def bytes_to_targets_latency(n: int = 5000) -> tuple[float, float]:
    """Per-frame latency (us) from one record's bytes to robot joint targets (BH3 and SAH)."""
    values, channels, cal = synthetic_stream(100.0)
    values = np.resize(values, (n, values.shape[1]))
    records = encode_records(values.astype(int))
    size = len(records) // n
    parser = RecordParser(len(channels))
    completer = HumanPoseCompleter(channels)
    mappings = [m for name, m in build_mappings(("bh3", "sah")).items()]
    clock = time.perf_counter_ns
    out = np.empty(n)
    for i in range(n):
        chunk = records[i * size:(i + 1) * size]
        t0 = clock()
        parsed = parser.feed(chunk)
        human = completer.complete(cal.apply(parsed.values[0], channels))
        for m in mappings:
            m.full(human)
        out[i] = clock() - t0
    return float(np.percentile(out, 50) / 1e3), float(np.percentile(out, 99) / 1e3)


def session_run(rate_hz: float, rrd: Path | None, live=None) -> dict:
    """Wall time of a session over a synthetic stream, with or without a rerun sink (and a
    live target: a graspsim.log.live.LiveTarget)."""
    values, channels, cal = synthetic_stream(rate_hz)
    model = load_model("default")
    sink = None
    if rrd is not None:
        from graspsim.log.rerun_sink import RerunSink

        sink = RerunSink(rrd, live=live)
    frames = [GloveFrame(i / rate_hz, i, v, channels, "raw") for i, v in enumerate(values)]
    t0, cpu0 = time.perf_counter(), time.process_time()
    config = SessionConfig(hands=HANDS, trace_every=sink.every if sink is not None else 0)
    with Session(config, model, sinks=[sink] if sink is not None else []) as session:
        session.begin(channels, rate_hz, cal, "raw")
        session.run(frames)
        events = len(session.events)
        # trial wall time as the results measured it (the logger's sampling observer runs
        # inside the trials' steps, so it is included when logging)
        trial_seconds = sum(o.result.seconds for e in session.events for o in e.outcomes
                            if o.result is not None)
    wall, cpu = time.perf_counter() - t0, time.process_time() - cpu0
    if sink is not None and sink.live is not None:
        sink.live.stop()
    stream_seconds = len(values) / rate_hz
    return {"wall_s": wall, "cpu_s": cpu, "stream_s": stream_seconds, "grasps": events,
            "trial_s": trial_seconds, "realtime_factor": stream_seconds / wall,
            "trial_log_s": sink.trial_log_seconds if sink is not None else 0.0}


class Receiver:
    """A headless `rerun` gRPC server on loopback saving what it receives (a --connect peer)."""

    def __init__(self, out: Path):
        import subprocess

        from graspsim.log.live import free_port, rerun_executable

        self.port = free_port()
        self.url = f"rerun+http://127.0.0.1:{self.port}/proxy"
        self.proc = subprocess.Popen([rerun_executable(), "--bind", "127.0.0.1", "--port",
                                      str(self.port), "--save", str(out)],
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL)
        from graspsim.log.live import check_reachable

        for _ in range(200):
            try:
                check_reachable(self.url, timeout=0.5)
                return
            except Exception:
                time.sleep(0.1)
        raise RuntimeError(f"no receiver at {self.url}")

    def stop(self) -> None:
        import signal

        self.proc.send_signal(signal.SIGINT)
        self.proc.wait(timeout=30)


def streaming(repeats: int) -> dict:
    """Real-time factor file-only vs file + live stream (--connect and --serve-web)."""
    from graspsim.log.live import LiveTarget, free_port

    runs = {"file": [], "connect": [], "serve-web": []}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for k in range(repeats):
            runs["file"].append(session_run(240.0, tmp / f"file{k}.rrd"))
            receiver = Receiver(tmp / f"received{k}.rrd")
            try:
                runs["connect"].append(session_run(240.0, tmp / f"connect{k}.rrd",
                                                   LiveTarget("connect", url=receiver.url)))
            finally:
                receiver.stop()
            target = LiveTarget("serve-web", web_port=free_port(), grpc_port=free_port())
            runs["serve-web"].append(session_run(240.0, tmp / f"web{k}.rrd", target))
    best = {mode: max(r["realtime_factor"] for r in rs) for mode, rs in runs.items()}
    cpu = {mode: min(r["cpu_s"] for r in rs) for mode, rs in runs.items()}
    for mode in ("connect", "serve-web"):
        print(f"streaming live ({mode}) + .rrd: real-time factor {best[mode]:.2f} vs "
              f"{best['file']:.2f} file only: ratio {best[mode] / best['file']:.3f} "
              f"(goal >= 0.95); CPU time of this process {cpu[mode]:.2f} s vs "
              f"{cpu['file']:.2f} s (ratio {cpu[mode] / cpu['file']:.3f})")
    return {"cpu_ratio_connect": round(cpu["connect"] / cpu["file"], 4),
            "cpu_ratio_serve_web": round(cpu["serve-web"] / cpu["file"], 4),
            "realtime_factor_file_only": round(best["file"], 3),
            "realtime_factor_connect": round(best["connect"], 3),
            "realtime_factor_serve_web": round(best["serve-web"], 3),
            "stream_ratio_connect": round(best["connect"] / best["file"], 4),
            "stream_ratio_serve_web": round(best["serve-web"] / best["file"], 4),
            "runs_per_mode": repeats}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--skip-demo", action="store_true", help="do not time the demo")
    parser.add_argument("--skip-stream", action="store_true",
                        help="do not measure live streaming")
    parser.add_argument("--only-stream", action="store_true",
                        help="measure live streaming only")
    parser.add_argument("--repeats", type=int, default=2,
                        help="session runs with and without logging, alternated (default 2)")
    args = parser.parse_args()
    if args.only_stream:
        print(json.dumps(streaming(args.repeats)))
        return

    p50, p99 = bytes_to_targets_latency()
    print(f"glove bytes -> BH3+SAH joint targets: p50 {p50:.1f} us, p99 {p99:.1f} us "
          "(goal p99 <= 200 us)")
    # alternate runs with and without logging and keep each one's fastest, so warm-up and
    # the shared machine's noise fall on both sides alike
    runs = {"bare": [], "logged": []}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeats):
            runs["bare"].append(session_run(240.0, None))
            runs["logged"].append(session_run(240.0, Path(tmp) / "bench.rrd"))
    bare = min(runs["bare"], key=lambda r: r["wall_s"])
    logged = min(runs["logged"], key=lambda r: r["wall_s"])
    overhead = logged["wall_s"] / bare["wall_s"]
    trial_overhead = (logged["trial_s"] + logged["trial_log_s"]) / bare["trial_s"]
    print(f"live session, 3 hands, 240 Hz, with logging: real-time factor "
          f"{logged['realtime_factor']:.2f} ({logged['stream_s']:.1f} s of glove data in "
          f"{logged['wall_s']:.2f} s, {logged['grasps']} grasps tried) (goal >= 3)")
    print(f"without logging: real-time factor {bare['realtime_factor']:.2f}; whole-session "
          f"logging overhead ratio {overhead:.3f}")
    print(f"trials: {bare['trial_s']:.2f} s without logging, {logged['trial_s']:.2f} s with the "
          f"sampling observer + {logged['trial_log_s']:.2f} s sending them: trial logging "
          f"overhead ratio {trial_overhead:.3f} (goal <= 1.15)")
    result = {"latency_p50_us": round(p50, 2), "latency_p99_us": round(p99, 2),
              "realtime_factor": round(logged["realtime_factor"], 3),
              "realtime_factor_no_logging": round(bare["realtime_factor"], 3),
              "logging_overhead": round(trial_overhead, 4),
              "session_logging_overhead": round(overhead, 4)}
    if not args.skip_stream:
        result.update(streaming(args.repeats))
    if not args.skip_demo:
        from graspsim.pipeline.demo import run_demo

        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            report = run_demo(Path(tmp), progress=False)
            demo_s = time.perf_counter() - t0
        print(f"demo: {len(report.events)} grasps in {demo_s:.1f} s (goal < 120 s)")
        result["demo_s"] = round(demo_s, 2)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
