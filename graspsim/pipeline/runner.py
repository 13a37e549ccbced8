"""Run one session over several glove sources, with the sinks the caller asks for, and report.

``run_sources`` is the engine behind ``graspsim run`` and ``graspsim demo``.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import replace
from pathlib import Path

from graspsim.pipeline.report import Report, ResultsWriter
from graspsim.pipeline.session import Session, SessionConfig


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


def _open_logger(rrd: str | Path | None, video: str | Path | None = None, live=None):
    """The rerun sink: a rerun file (beside the video when only a video is asked for) and/or
    a live viewer (``live``: a graspsim.log.live.LiveTarget)."""
    if not rrd and not video and live is None:
        return None
    from graspsim.log.rerun_sink import RerunSink

    path = Path(rrd) if rrd else Path(video).with_suffix(".rrd") if video else None
    return RerunSink(path, video=video, live=live)


def run_sources(sources: Iterable, config: SessionConfig, classifier: str = "default",
                rrd: str | Path | None = None, video: str | Path | None = None,
                progress: bool = True, total: int | None = None,
                results: str | Path | None = None, append_results: bool = False, live=None,
                announce: Callable[[object], None] | None = None) -> Report:
    """Run one session over several sources (each a SessionSource) and report.

    With ``results``, every trial's row is appended to that CSV as it happens (to the rows
    already there with ``append_results``); the rerun file is finished even when a source
    fails half-way or the run is interrupted (Ctrl-C, SIGTERM, SIGHUP: re-raised as
    :class:`~graspsim.safety.Interrupted` saying what was kept), so nothing produced is lost.
    ``live`` (a graspsim.log.live.LiveTarget) also streams the recording to a viewer;
    ``announce`` receives the started graspsim.log.live.LiveStream before the first frame.
    """
    from graspsim.classify.store import load_model

    model = load_model(classifier)
    report = Report(config.hands)
    start = time.perf_counter()
    logger = _open_logger(rrd, video, live)
    if logger is not None and logger.live is not None and announce is not None:
        announce(logger.live)
    sinks = []
    if logger is not None:
        sinks.append(logger)
        config = replace(config, trace_every=logger.every,
                         render_every=logger.video_every if video else 0)
    sources = list(sources) if total is None else sources
    bar = Progress(total if total is not None else len(sources), progress)
    writer = ResultsWriter(results, append=append_results) if results else None
    if writer is not None:
        sinks.append(writer)
    session = Session(config, model, sinks=sinks)
    interrupted = None
    try:
        for source in sources:
            events = session.run_source(source)
            last = events[-1] if events else None
            bar.step(f"{Path(source.name).name}: " + (
                f"{last.prediction.label}" if last else "no grasp found"))
    except KeyboardInterrupt as exc:  # Ctrl-C, SIGTERM, SIGHUP: close everything, then say so
        interrupted = exc
    finally:
        from graspsim.safety import interrupts_deferred

        with interrupts_deferred() as late:  # a signal now must not cut the closing short
            report.events = list(session.events)
            report.frames, report.dropped = session.frames, session.dropped
            session.close()
            bar.finish()
            if writer is not None:
                writer.close()
                report.results_path = writer.path
    interrupted = interrupted or (late[0] if late else None)
    report.seconds = time.perf_counter() - start
    if logger is not None:
        report.rrd_path = logger.path
    if interrupted is not None:
        from graspsim.safety import with_kept

        kept = []
        if writer is not None:
            kept.append(f"kept {len(report.events)} grasp(s) ({writer.rows} row(s)) in "
                        f"{writer.path}")
        if logger is not None:
            kept.append(f"{logger.path} finalised")
        raise with_kept(interrupted, "; ".join(kept) or "nothing was being written") \
            from interrupted
    return report
