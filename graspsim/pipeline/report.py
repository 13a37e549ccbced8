"""What a session found: the summary table, JSON, and results.csv (one row per grasp and hand).

:class:`ResultsWriter` is a sink: it appends each hand's row as its trial is done, flushed,
so a crash keeps the rows written so far.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

from graspsim.errors import GraspSimError
from graspsim.log.events import GraspEvent, GraspRecognised, HandOutcome, TrialDone

#: Columns of results.csv, one row per (grasp, hand).
RESULT_COLUMNS = ("grasp", "source", "true_type", "recognised", "probability", "chosen",
                  "hand", "object", "seed", "success", "reason", "lift_displacement_mm",
                  "epsilon", "force_closure", "steps", "trial_seconds", "plan_source", "plan_id",
                  "mapped_success", "mapped_reason")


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

    def mapped_success_rates(self) -> dict[str, float]:
        """Per hand: share of the glove's mapped grasps (unrefined) that held; {} without."""
        out = {}
        for hand in self.hands:
            ran = [o.mapped.success for e in self.events for o in e.outcomes
                   if o.hand == hand and o.mapped is not None]
            if ran:
                out[hand] = sum(ran) / len(ran)
        return out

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
                     + "   success: " + ", ".join(
                         f"{h} {r * 100:.0f} %" if r == r else f"{h} n/a (no trials)"
                         for h, r in rates.items()))
        mapped = self.mapped_success_rates()
        if mapped:
            lines.append("the glove's mapped grasps before refining: " + ", ".join(
                f"{h} {r * 100:.0f} %" for h, r in mapped.items()))
        lines.append(f"frames: {self.frames} (dropped {self.dropped})   "
                     f"wall time: {self.seconds:.1f} s")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """JSON-ready summary with one row per (grasp, hand)."""
        return {"grasps": len(self.events), "frames": self.frames, "dropped": self.dropped,
                "recognition_accuracy": self.recognition_accuracy(),
                "success_rates": self.success_rates(),
                "mapped_success_rates": self.mapped_success_rates(),
                "seconds": round(self.seconds, 3),
                "rows": self.rows()}


def outcome_row(grasp: GraspRecognised | GraspEvent, o: HandOutcome) -> dict:
    """The results.csv row of one hand's trial of one grasp."""
    p = grasp.prediction.probabilities.get(grasp.prediction.label, 0.0)
    r = o.result
    q = None if r is None else r.quality
    return {
        "grasp": grasp.index, "source": grasp.source, "true_type": grasp.true_label or "",
        "recognised": grasp.prediction.label, "probability": round(p, 4),
        "chosen": grasp.chosen, "hand": o.hand, "object": o.object or "",
        "seed": "" if r is None or r.seed is None else r.seed,
        "success": "" if r is None else bool(r.success),
        "reason": o.skipped if r is None else (r.reason or ""),
        "lift_displacement_mm": "" if r is None else round(r.lift_displacement * 1000, 2),
        "epsilon": "" if q is None else round(q.epsilon, 5),
        "force_closure": "" if q is None else bool(q.force_closure),
        "steps": "" if r is None else r.steps,
        "trial_seconds": "" if r is None else round(r.seconds, 4),
        "plan_source": "" if r is None else r.plan_source,
        "plan_id": "" if r is None else r.plan_id,
        "mapped_success": "" if o.mapped is None else bool(o.mapped.success),
        "mapped_reason": "" if o.mapped is None else (o.mapped.reason or ""),
    }


def event_rows(e: GraspEvent) -> list[dict]:
    """The results.csv rows of one grasp: one per hand."""
    return [outcome_row(e, o) for o in e.outcomes]


class ResultsWriter:
    """A sink writing results.csv as trials happen (flushed per row, so a crash keeps them)."""

    def __init__(self, path: str | Path, append: bool = False):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        header = ",".join(RESULT_COLUMNS)
        keep = append and self.path.is_file() and self.path.stat().st_size > 0
        if keep:
            with open(self.path, newline="", errors="replace") as fh:
                first = fh.readline().strip()
            if first != header:
                raise GraspSimError(f"{self.path}: cannot append, its header is not a "
                                    "graspsim results header (choose another --results file)")
        self._fh = open(self.path, "a" if keep else "w", newline="")  # noqa: SIM115
        self._writer = csv.DictWriter(self._fh, fieldnames=RESULT_COLUMNS)
        if not keep:
            self._writer.writeheader()
        self._fh.flush()
        self.rows = 0

    def write(self, event: GraspEvent) -> None:
        """Append one grasp's rows."""
        self._writer.writerows(event_rows(event))
        self._fh.flush()

    # Sink hooks: only trials write rows
    def begin(self, event) -> None:
        """Nothing to do at the start."""

    def on_stream(self, event) -> None:
        """Nothing to do per stream."""

    def on_frame(self, event) -> None:
        """Nothing to do per frame."""

    def on_grasp(self, event) -> None:
        """Rows come with the trials."""

    def on_trial(self, event: TrialDone) -> None:
        """Append one hand's row."""
        self._writer.writerow(outcome_row(event.grasp, event.outcome))
        self._fh.flush()
        self.rows += 1

    def end(self, event=None) -> None:
        """Close the file."""
        self.close()

    def close(self) -> None:
        """Close the file (idempotent)."""
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self) -> ResultsWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
