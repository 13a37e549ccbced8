"""The main job: replay recordings through the whole pipeline and report per grasp and hand.

``run_demo`` picks shipped recordings (a few per grasp type, from different subjects), runs
one :class:`~graspsim.pipeline.Session` over them, and writes ``results.csv`` and a rerun
recording. ``run_sources`` is the general form behind ``graspsim run``.
"""

from __future__ import annotations

import csv
import sys
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from graspsim import assets
from graspsim.errors import GraspSimError
from graspsim.pipeline import GraspEvent, Session, SessionConfig
from graspsim.types import GRASP_TYPES

#: Columns of results.csv, one row per (grasp, hand).
RESULT_COLUMNS = ("grasp", "source", "true_type", "recognised", "probability", "chosen",
                  "hand", "object", "seed", "success", "reason", "lift_displacement_mm",
                  "epsilon", "force_closure", "steps", "trial_seconds")


@dataclass
class Report:
    """Everything a session found, with the files it wrote."""

    hands: tuple[str, ...]
    events: list[GraspEvent] = field(default_factory=list)
    frames: int = 0
    dropped: int = 0
    seconds: float = 0.0
    results_path: Path | None = None
    rrd_path: Path | None = None

    def rows(self) -> list[dict]:
        """One flat row per (grasp, hand)."""
        return [row for e in self.events for row in event_rows(e)]

    def write_csv(self, path: Path) -> Path:
        """Write results.csv."""
        with ResultsWriter(path) as writer:
            for e in self.events:
                writer.write(e)
        self.results_path = path
        return path

    def recognition_accuracy(self) -> float | None:
        """Share of grasps whose recognised type equals the true one (None without labels)."""
        known = [e for e in self.events if e.true_label]
        if not known:
            return None
        return sum(e.prediction.label == e.true_label for e in known) / len(known)

    def success_rates(self) -> dict[str, float]:
        """Per hand: share of its trials that succeeded."""
        out = {}
        for hand in self.hands:
            ran = [e.success(hand) for e in self.events if e.success(hand) is not None]
            out[hand] = sum(ran) / len(ran) if ran else float("nan")
        return out

    def table(self) -> str:
        """The summary table: true vs recognised type and success per hand, per grasp."""
        head = f"{'#':>3} {'true type':<14}{'recognised':<14}{'p':>5}  {'object':<11}"
        head += "".join(f"{h:>17}" for h in self.hands)
        lines = [head, "-" * len(head)]
        for e in self.events:
            p = e.prediction.probabilities.get(e.prediction.label, 0.0)
            obj = next((o.object for o in e.outcomes if o.object), "") or ""
            cells = []
            for h in self.hands:
                o = next((o for o in e.outcomes if o.hand == h), None)
                if o is None or o.result is None:
                    cells.append("skipped")
                else:
                    cells.append("ok" if o.result.success else (o.result.reason or "fail"))
            lines.append(f"{e.index:>3} {(e.true_label or '-'):<14}{e.prediction.label:<14}"
                         f"{p:5.2f}  {obj:<11}" + "".join(f"{c:>17}" for c in cells))
        lines.append("-" * len(head))
        acc = self.recognition_accuracy()
        rates = self.success_rates()
        lines.append(f"grasps: {len(self.events)}   recognised correctly: "
                     + ("n/a" if acc is None else f"{acc * 100:.0f} %")
                     + "   success: " + ", ".join(f"{h} {r * 100:.0f} %" for h, r in
                                                  rates.items()))
        lines.append(f"frames: {self.frames} (dropped {self.dropped})   "
                     f"wall time: {self.seconds:.1f} s")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """JSON-ready summary with one row per (grasp, hand)."""
        return {"grasps": len(self.events), "frames": self.frames, "dropped": self.dropped,
                "recognition_accuracy": self.recognition_accuracy(),
                "success_rates": self.success_rates(), "seconds": round(self.seconds, 3),
                "rows": self.rows()}


def event_rows(e: GraspEvent) -> list[dict]:
    """The results.csv rows of one grasp: one per hand."""
    p = e.prediction.probabilities.get(e.prediction.label, 0.0)
    rows = []
    for o in e.outcomes:
        r = o.result
        q = getattr(r, "quality", None)
        rows.append({
            "grasp": e.index, "source": e.source, "true_type": e.true_label or "",
            "recognised": e.prediction.label, "probability": round(p, 4),
            "chosen": e.chosen, "hand": o.hand, "object": o.object or "",
            "seed": "" if r is None or r.seed is None else r.seed,
            "success": "" if r is None else bool(r.success),
            "reason": o.skipped if r is None else (r.reason or ""),
            "lift_displacement_mm": "" if r is None else round(r.lift_displacement * 1000, 2),
            "epsilon": "" if q is None else round(q.epsilon, 5),
            "force_closure": "" if q is None else bool(q.force_closure),
            "steps": "" if r is None else r.steps,
            "trial_seconds": "" if r is None else round(r.seconds, 4),
        })
    return rows


class ResultsWriter:
    """results.csv written as grasps happen (flushed per grasp, so a crash keeps the rows)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fh = open(self.path, "w", newline="")  # noqa: SIM115 - closed in close()
        self._writer = csv.DictWriter(self._fh, fieldnames=RESULT_COLUMNS)
        self._writer.writeheader()
        self._fh.flush()

    def write(self, event: GraspEvent) -> None:
        """Append one grasp's rows."""
        self._writer.writerows(event_rows(event))
        self._fh.flush()

    def close(self) -> None:
        """Close the file (idempotent)."""
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self) -> ResultsWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Progress:
    """One status line on stderr, redrawn in place on a TTY; silent when disabled."""

    def __init__(self, total: int, enabled: bool):
        self.total, self.done = total, 0
        self.enabled = enabled and sys.stderr.isatty()

    def step(self, text: str) -> None:
        """Advance by one and show ``text``."""
        self.done += 1
        if self.enabled:
            sys.stderr.write(f"\r[{self.done:>3}/{self.total}] {text[:70]:<70}")
            sys.stderr.flush()

    def finish(self) -> None:
        """End the status line."""
        if self.enabled:
            sys.stderr.write("\n")


def _open_sink(rrd: str | Path | None, video: str | Path | None = None):
    """The session's logger: a rerun file (beside the video when only a video is asked for)."""
    if not rrd and not video:
        return None
    from graspsim.log.session import SessionLogger

    return SessionLogger(Path(rrd) if rrd else Path(video).with_suffix(".rrd"), video=video)


def run_sources(sources: Iterable, config: SessionConfig, classifier: str = "default",
                rrd: str | Path | None = None, video: str | Path | None = None,
                progress: bool = True, total: int | None = None,
                results: str | Path | None = None) -> Report:
    """Run one session over several sources (each a SessionSource) and report.

    With ``results``, every grasp's rows are appended to that CSV as it happens; the rerun
    file is finished even when a source fails half-way, so nothing produced is lost.
    """
    from graspsim.classify.store import load_model

    model = load_model(classifier)
    report = Report(config.hands)
    start = time.perf_counter()
    sink = _open_sink(rrd, video)
    sources = list(sources) if total is None else sources
    bar = Progress(total if total is not None else len(sources), progress)
    writer = ResultsWriter(results) if results else None
    session = Session(config, model, sink=sink, on_event=writer.write if writer else None)
    try:
        for source in sources:
            events = session.run_source(source)
            last = events[-1] if events else None
            bar.step(f"{Path(source.name).name}: " + (
                f"{last.prediction.label}" if last else "no grasp found"))
        report.events = list(session.events)
        report.frames, report.dropped = session.frames, session.dropped
    finally:
        report.events = list(session.events)
        session.close()
        bar.finish()
        if writer is not None:
            writer.close()
            report.results_path = writer.path
    report.seconds = time.perf_counter() - start
    if rrd:
        report.rrd_path = Path(rrd)
    return report


def demo_recordings(per_type: int, folder: str | Path | None = None) -> list[Path]:
    """A few recordings per grasp type, from different subjects (default: recordings/demo).

    The shipped demo set comes from subjects the shipped classifiers never saw, so the demo's
    recognition figures are held-out figures.
    """
    root = Path(folder) if folder else assets.data_dir("recordings") / "demo"
    subjects = sorted(p for p in root.iterdir() if p.is_dir()) if root.is_dir() else []
    if not subjects:
        raise GraspSimError(f"{root}: no subject folders with recordings")
    picked = []
    for k, grasp_type in enumerate(GRASP_TYPES):
        for i in range(per_type):
            subject = subjects[i % len(subjects)]
            files = sorted(subject.glob(f"{grasp_type}_*.csv"))
            if files:
                picked.append(files[(i // len(subjects) + k) % len(files)])
    if not picked:
        raise GraspSimError(f"{root}: no <grasp_type>_NN.csv recordings in its subject folders")
    return picked


def run_demo(out: Path, per_type: int = 3, hands: tuple[str, ...] = ("human", "bh3", "sah"),
             classifier: str = "default", recordings: str | Path | None = None,
             rrd: bool = True, progress: bool = True, seed: int = 0) -> Report:
    """Replay shipped recordings through the pipeline; write results.csv and demo.rrd."""
    from graspsim.pipeline_sources import replay_source

    files = demo_recordings(per_type, recordings)
    out.mkdir(parents=True, exist_ok=True)
    rrd_path = out / "demo.rrd" if rrd else None
    config = SessionConfig(hands=hands, seed=seed)
    sources = (replay_source(f) for f in files)
    return run_sources(sources, config, classifier, rrd=rrd_path, progress=progress,
                       total=len(files), results=out / "results.csv")
