"""The main job: replay shipped recordings through the whole pipeline and report per grasp and hand.

``run_demo`` picks shipped recordings (a few per grasp type, from different subjects), runs
one session over them (graspsim.pipeline.runner), and writes ``results.csv`` and a rerun
recording.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from graspsim import assets
from graspsim.errors import GraspSimError
from graspsim.pipeline.report import Report
from graspsim.pipeline.runner import run_sources
from graspsim.pipeline.session import SessionConfig
from graspsim.pipeline.sources import replay_source
from graspsim.types import GRASP_TYPES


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
                chosen = files[(i // len(subjects) + k) % len(files)]
                if chosen not in picked:  # each recording once, however many are asked for
                    picked.append(chosen)
    if not picked:
        raise GraspSimError(f"{root}: no <grasp_type>_NN.csv recordings in its subject folders")
    return picked


def recordings_per_type(folder: str | Path | None = None) -> dict[str, int]:
    """How many recordings of each grasp type the demo folder holds (default: recordings/demo)."""
    root = Path(folder) if folder else assets.data_dir("recordings") / "demo"
    subjects = sorted(p for p in root.iterdir() if p.is_dir()) if root.is_dir() else []
    return {t: sum(len(list(s.glob(f"{t}_*.csv"))) for s in subjects) for t in GRASP_TYPES}


def run_demo(out: Path, per_type: int = 3, hands: tuple[str, ...] = ("human", "bh3", "sah"),
             classifier: str = "default", recordings: str | Path | None = None,
             rrd: bool = True, progress: bool = True, seed: int = 0, live=None,
             announce: Callable[[object], None] | None = None, grasp: str = "glove",
             refine_budget: int = 96) -> Report:
    """Replay shipped recordings through the pipeline; write results.csv and demo.rrd.

    ``live`` (a graspsim.log.live.LiveTarget) also streams the recording to a viewer.
    """
    files = demo_recordings(per_type, recordings)
    out.mkdir(parents=True, exist_ok=True)
    rrd_path = out / "demo.rrd" if rrd else None
    config = SessionConfig(hands=hands, seed=seed, grasp=grasp, refine_budget=refine_budget)
    sources = (replay_source(f) for f in files)
    return run_sources(sources, config, classifier, rrd=rrd_path, progress=progress,
                       total=len(files), results=out / "results.csv", live=live,
                       announce=announce)
