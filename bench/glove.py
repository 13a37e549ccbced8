"""Glove benchmark: parser throughput, read -> calibrated angles latency, synthetic-set baseline,
peak memory of replaying (and classifying) a >= 200 MB CSV recording.

Run: .venv/bin/python bench/glove.py  (prints figures, then one JSON line)
     .venv/bin/python bench/glove.py --memory-only  (only the large-recording memory figure)
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from graspsim.assets import data_dir
from graspsim.glove.calibration import Calibration
from graspsim.glove.protocol import RecordParser, encode_record, encode_records
from graspsim.glove.recording_io import read_recording
from graspsim.types import FINGER15_CHANNELS, GRASP_TYPES


def parse_throughput(n_records: int = 200_000, chunk: int = 4096, corrupt: float = 0.0) -> float:
    """Records parsed per second from a byte buffer fed in ``chunk``-byte reads."""
    rng = np.random.default_rng(0)
    data = bytearray(encode_records(rng.integers(1, 255, (n_records, 22))))
    for i in np.flatnonzero(rng.random(n_records) < corrupt):
        data[i * 24 + int(rng.integers(1, 23))] = 0
    data = bytes(data)
    parser = RecordParser(22)
    t0 = time.perf_counter()
    for i in range(0, len(data), chunk):
        parser.feed(data[i:i + chunk])
    dt = time.perf_counter() - t0
    return parser.frames / dt


def frame_latency(n: int = 20_000) -> tuple[float, float]:
    """Per-frame latency (us) from one record's bytes to calibrated angles: p50, p99."""
    rng = np.random.default_rng(1)
    records = [encode_record(v) for v in rng.integers(1, 255, (n, 22))]
    cal = Calibration.nominal()
    parser = RecordParser(22)
    out = np.empty(n)
    clock = time.perf_counter_ns
    for i, rec in enumerate(records):
        t0 = clock()
        parsed = parser.feed(rec)
        cal.apply(parsed.values[0])
        out[i] = clock() - t0
    return float(np.percentile(out, 50) / 1e3), float(np.percentile(out, 99) / 1e3)


def baseline_accuracy() -> dict:
    """Leave-one-subject-out nearest-class-mean accuracy on the shipped synthetic set.

    Features: the 15 finger channels of CyberGlove-18, calibrated with each subject's fitted
    calibration.yaml, at the hold key frame (middle of the hold phase) minus the rest mean.
    """
    root = data_dir("recordings") / "synthetic"
    feats, labels, groups = [], [], []
    for folder in sorted(p for p in root.iterdir() if p.is_dir()):
        cal = Calibration.load(folder / "calibration.yaml")
        for path in sorted(folder.glob("*_[0-9][0-9].csv")):
            rec = read_recording(path)
            idx = [rec.channels.index(c) for c in FINGER15_CHANNELS]
            ang = cal.apply(rec.values)[:, idx]
            phases = np.asarray(rec.phases)
            hold = np.flatnonzero(phases == "hold")
            feats.append(ang[hold[len(hold) // 2]] - ang[phases == "rest"].mean(axis=0))
            labels.append(GRASP_TYPES.index(rec.meta["grasp_type"]))
            groups.append(folder.name)
    x, y, g = np.degrees(feats), np.array(labels), np.array(groups)
    ncm, qda = [], []
    from sklearn.discriminant_analysis import QuadraticDiscriminantAnalysis

    for subject in np.unique(g):
        train, test = g != subject, g == subject
        means = np.array([x[train & (y == k)].mean(axis=0) for k in range(len(GRASP_TYPES))])
        pred = np.argmin(((x[test, None, :] - means[None]) ** 2).sum(-1), axis=1)
        ncm.append(float(np.mean(pred == y[test])))
        model = QuadraticDiscriminantAnalysis(reg_param=0.05).fit(x[train], y[train])
        qda.append(float(model.score(x[test], y[test])))
    return {"trials": int(len(y)), "subjects": int(len(np.unique(g))),
            "ncm_loso_accuracy": float(np.mean(ncm)), "ncm_per_subject": ncm,
            "qda_loso_accuracy": float(np.mean(qda))}


_CHILD = """
import resource, sys
from graspsim.cli import main
code = main(sys.argv[1:])
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, code)
"""


def write_large_recording(path: Path, target_bytes: int, phases: bool = True) -> tuple[int, int]:
    """A long raw CSV of the shipped s01 rows, retimed at 50 Hz: (frames, channels).

    Written in blocks (never held whole); rows keep their label and (if ``phases``) phase
    columns.
    """
    folder = data_dir("recordings") / "synthetic" / "s01"
    header, bodies = None, []
    for f in sorted(folder.glob("*_[0-9][0-9].csv")):
        lines = f.read_text().splitlines()
        start = next(i for i, line in enumerate(lines) if line.startswith("time,"))
        header = header or lines[: start + 1]
        bodies += [line.split(",", 1)[1] for line in lines[start + 1:]]
    if not phases:
        header[-1] = header[-1].rsplit(",", 1)[0]
        bodies = [b.rsplit(",", 1)[0] for b in bodies]
    channels = len(header[-1].split(",")) - (3 if phases else 2)  # time, ..., label[, phase]
    frames = 0
    with open(path, "w") as fh:
        fh.write("\n".join(header) + "\n")
        written = fh.tell()
        while written < target_bytes:
            block = "".join(f"{(frames + i) / 50:.2f},{bodies[(frames + i) % len(bodies)]}\n"
                            for i in range(20_000))
            fh.write(block)
            written += len(block)
            frames += 20_000
    return frames, channels


def _child_peak_kib(args: list[str]) -> int:
    """Peak resident set (KiB, ru_maxrss) of a fresh interpreter running ``graspsim ARGS``."""
    out = subprocess.run([sys.executable, "-c", _CHILD, *args], capture_output=True, text=True,
                         check=False)
    last = out.stdout.strip().splitlines()[-1].split()
    if len(last) != 2:
        raise RuntimeError(f"child failed: {out.stderr[-500:]}")
    return int(last[0])


def large_recording_memory(target_mb: int = 210) -> dict:
    """Peak RSS increase of ``glove replay`` and ``classify predict`` on a >= 200 MB CSV.

    Each command runs in a fresh child process; the baseline is the same command on the first
    2,000 frames of the same file (same imports, same model), so the difference is what the
    large file costs. The ratio divides it by the decoded array, frames x channels x 4 bytes.
    Two files: with a phase column (predict segments by phases) and without (predict runs the
    velocity segmenter; ``--stream`` the online classifier).
    """
    model = str(data_dir("classifiers") / "default")
    predict = ["classify", "predict", "--model", model, "--json"]
    cases = {True: (("replay", ["glove", "replay", "--json"]), ("predict", predict)),
             False: (("predict_velocity", predict), ("predict_stream", [*predict, "--stream"]))}
    out: dict = {}
    for phases, commands in cases.items():
        with tempfile.TemporaryDirectory() as tmp:
            big, small = Path(tmp) / "s01" / "long.csv", Path(tmp) / "s01" / "short.csv"
            big.parent.mkdir()
            cal = data_dir("recordings") / "synthetic" / "s01" / "calibration.yaml"
            (big.parent / "calibration.yaml").write_text(cal.read_text())
            frames, channels = write_large_recording(big, target_mb * 1_000_000, phases)
            with open(big) as src, open(small, "w") as dst:
                for i, line in enumerate(src):
                    dst.write(line)
                    if i > 2_020:
                        break
            decoded = frames * channels * 4
            key = "" if phases else "_no_phase"
            out.update({f"file{key}_mb": big.stat().st_size / 1e6, f"frames{key}": frames,
                        f"channels{key}": channels, f"decoded_f32{key}_mb": decoded / 1e6})
            for name, args in commands:
                base = _child_peak_kib([*args, str(small)])
                peak = _child_peak_kib([*args, str(big)])
                extra = (peak - base) * 1024
                out[f"{name}_peak_mb"] = peak * 1024 / 1e6
                out[f"{name}_extra_mb"] = extra / 1e6
                out[f"{name}_ratio"] = extra / decoded
    return out


def main() -> None:
    """Run every figure and print a final JSON line."""
    if "--memory-only" in sys.argv:
        mem = large_recording_memory()
        _print_memory(mem)
        print(json.dumps(mem))
        return
    clean = parse_throughput()
    dirty = parse_throughput(corrupt=0.01)
    p50, p99 = frame_latency()
    print(f"parser, clean stream, 4 KiB reads: {clean:,.0f} records/s (goal >= 50,000)")
    print(f"parser, 1% corrupt records:        {dirty:,.0f} records/s")
    print(f"read -> calibrated angles, one record per read: p50 {p50:.1f} us, p99 {p99:.1f} us "
          "(goal p99 <= 50 us)")
    result = {"records_per_s": clean, "records_per_s_1pct_corrupt": dirty,
              "latency_p50_us": p50, "latency_p99_us": p99}
    if (data_dir("recordings") / "synthetic").is_dir():
        base = baseline_accuracy()
        print(f"synthetic set ({base['subjects']} subjects, {base['trials']} trials), "
              f"leave-one-subject-out: nearest-class-mean {100 * base['ncm_loso_accuracy']:.1f} %"
              f", QDA {100 * base['qda_loso_accuracy']:.1f} %")
        result.update({k: v for k, v in base.items() if k != "ncm_per_subject"})
    mem = large_recording_memory()
    _print_memory(mem)
    result.update(mem)
    print(json.dumps(result))


def _print_memory(mem: dict) -> None:
    for key, names in (("", ("replay", "predict")),
                       ("_no_phase", ("predict_velocity", "predict_stream"))):
        print(f"large CSV{' without a phase column' if key else ''}: "
              f"{mem[f'file{key}_mb']:.0f} MB, {mem[f'frames{key}']:,} frames x "
              f"{mem[f'channels{key}']} channels = {mem[f'decoded_f32{key}_mb']:.0f} MB as float32")
        _print_ratios(mem, names)


def _print_ratios(mem: dict, names) -> None:
    for name in names:
        print(f"  {name}: peak RSS {mem[f'{name}_peak_mb']:.0f} MB, "
              f"+{mem[f'{name}_extra_mb']:.0f} MB over the same command on 2,000 frames = "
              f"{mem[f'{name}_ratio']:.2f}x the float32 array (goal <= 2x)")


if __name__ == "__main__":
    main()
