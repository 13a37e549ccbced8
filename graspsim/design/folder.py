"""A design study's output folder: its manifest, lock, logs and JSON results.

``DIR/design.json`` names the spec (and its hash); ``DIR/study.db`` is the Optuna study
(SQLite); ``DIR/history.jsonl`` has one line per finished design and ``DIR/events.jsonl``
one per design started or finished (both flushed and fsynced line by line);
``DIR/base.json`` and ``DIR/heldout.json`` hold the base hand's and the finalists' scores;
``DIR/hands/`` the designs as hand folders; ``DIR/trials/`` and ``DIR/heldout/`` their
experiments. One writer at a time (``DIR/.lock``, taken over from a killed writer).
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

from graspsim import __version__
from graspsim.design.spec import DesignSpec
from graspsim.errors import GraspSimError
from graspsim.experiments.store import LOCK, FolderLock
from graspsim.safety import atomic_output

MANIFEST = "design.json"
STUDY_DB = "study.db"
HISTORY = "history.jsonl"
EVENTS = "events.jsonl"
BASE = "base.json"
HELDOUT = "heldout.json"
#: Everything a study writes into its folder (what --force replaces).
OUTPUTS = (MANIFEST, STUDY_DB, HISTORY, EVENTS, BASE, HELDOUT, "hands", "trials", "heldout",
           "heldout_objects", "training_objects")


def storage_url(root: str | Path) -> str:
    """The SQLite URL of a study folder's database."""
    return f"sqlite:///{(Path(root) / STUDY_DB).resolve()}"


def write_json(path: Path, data) -> None:
    """Write JSON atomically (the old file or the new one, never half of one)."""
    with atomic_output(path) as tmp:
        tmp.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")


def read_json(path: Path, default=None):
    """A JSON file's content (``default`` when it does not exist)."""
    if not path.is_file():
        return default
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise GraspSimError(f"{path}: not JSON ({exc})") from None


def append_line(path: Path, data: dict) -> None:
    """Append one JSON line and force it to disk."""
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(json.dumps(data, sort_keys=True) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def read_lines(path: Path) -> list[dict]:
    """The JSON lines of a log (a last line cut by a kill is left out)."""
    if not path.is_file():
        return []
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return out


class StudyFolder:
    """A study's output folder, opened by one writer."""

    def __init__(self, root: str | Path, spec: DesignSpec):
        self.root = Path(root)
        self.spec = spec
        self.lock = FolderLock(self.root)
        self.resumed = False

    def manifest(self) -> dict:
        """What ``design.json`` holds."""
        return {"name": self.spec.name, "spec_hash": self.spec.hash,
                "spec_file": str(self.spec.source), "spec": self.spec.to_dict(),
                "graspsim_version": __version__, "study_name": self.spec.name,
                "storage": STUDY_DB}

    def open(self, force: bool = False) -> StudyFolder:
        """Create or resume the folder: a folder of another spec, or holding other files, is
        refused unless ``force`` (which removes the study's earlier outputs)."""
        if self.root.exists() and not self.root.is_dir():
            raise GraspSimError(f"{self.root}: is a file; give a folder for the study")
        if not self.root.parent.is_dir():
            raise GraspSimError(f"{self.root}: folder {self.root.parent} does not exist")
        self.root.mkdir(exist_ok=True)
        self.lock.acquire()
        try:
            self._check(force)
            write_json(self.root / MANIFEST, self.manifest())
        except BaseException:
            self.lock.release()
            raise
        return self

    def _check(self, force: bool) -> None:
        old = read_json(self.root / MANIFEST)
        others = sorted(p.name for p in self.root.iterdir() if p.name != LOCK)
        if not others:
            return
        same = old is not None and old.get("spec_hash") == self.spec.hash
        if same and not force:
            self.resumed = True
            return
        if not force:
            why = (f"holds the study of another spec ({old.get('spec_file')}, hash "
                   f"{old.get('spec_hash')})" if old is not None
                   else f"is not empty ({', '.join(others[:3])})")
            raise GraspSimError(f"{self.root}: {why}; use --force to replace the study, or "
                                "choose another folder")
        for name in OUTPUTS:
            path = self.root / name
            if path.is_dir():
                shutil.rmtree(path)
            elif path.exists():
                path.unlink()

    def close(self) -> None:
        """Release the lock (idempotent)."""
        self.lock.release()

    def __enter__(self) -> StudyFolder:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
