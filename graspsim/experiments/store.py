"""The results store: one Parquet row per trial, committed in small part files.

A results folder holds ``_experiment.json`` (the spec, its hash, the graspsim version, the
schema), ``part-NNNNNN-PID.parquet`` files and, while a run writes, ``.lock``. A part is
written to a hidden temporary file, fsynced and renamed into place, so a part either exists
whole or not at all: the folder listing is the index of what is stored, a ``kill -9`` loses
only the trials in flight, and a re-run skips every key already stored. The leading ``_``
and ``.`` keep pyarrow from reading the manifest and lock as data, so
``pandas.read_parquet(FOLDER)`` reads every stored trial.

Schema (one row per trial; units in the column names):

====================================  ======================================================
``key``                               canonical key string (hand, object, type, seed, params)
``hand``, ``object``, ``grasp_type``  the key's names
``seed_index``                        the spec's seed index; ``seed``: the derived trial seed
``param_<name>``                      one float column per swept parameter
``experiment``, ``spec_hash``,        which experiment and code wrote the row
``graspsim_version``
``status``                            ``ok`` (the trial ran), ``not_supported`` (the hand has
                                      no such grasp type) or ``failed`` (it raised or its
                                      worker died; ``error`` holds the text)
``success``, ``reason``               the verdict; reason is a failure reason, ``""`` on
                                      success, ``not_supported`` or ``error``
``lift_displacement_mm``,             object motion relative to the palm over lift + hold
``lift_rotation_deg``
``<d>_displacement_mm``,              per disturbance direction d in px mx py my pz mz
``<d>_rotation_deg``, ``<d>_held``    (null when the test did not run)
``epsilon``, ``gws_volume``,          analytic quality at the end of closing (null without
``force_closure``, ``contact_points``   contacts; epsilon also null without force closure,
                                      where no wrench-space margin exists)
``contacts_per_finger``               JSON object finger -> contact points (palm included)
``total_normal_force_n``              sum of contact normal forces at the end of closing
``accel_m_s2``                        disturbance acceleration used
``steps``, ``sim_time_s``,            physics steps, simulated and wall-clock seconds
``wall_time_s``
``plan_source``, ``plan_id``,         where the trial's plan came from (rule, library,
``plan_file``                         search; sim/request.py), its content hash and its file
                                      (a library plan, or a searched one in ``plans/``)
``replay``                            the one ``graspsim trial`` command that re-runs the row
``error``                             error text of a failed row, else ``""``
====================================  ======================================================
"""

from __future__ import annotations

import json
import os
import socket
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from graspsim import __version__
from graspsim.errors import GraspSimError

MANIFEST = "_experiment.json"
LOCK = ".lock"
PART_GLOB = "part-*.parquet"
#: Disturbance directions as column prefixes.
DIRECTION_COLUMNS: dict[str, str] = {"+x": "px", "-x": "mx", "+y": "py", "-y": "my",
                                     "+z": "pz", "-z": "mz"}
STATUSES = ("ok", "not_supported", "failed")

_BASE_FIELDS: list[tuple[str, pa.DataType]] = [
    ("key", pa.string()), ("hand", pa.string()), ("object", pa.string()),
    ("grasp_type", pa.string()), ("seed_index", pa.int64()), ("seed", pa.int64()),
]
_RESULT_FIELDS: list[tuple[str, pa.DataType]] = [
    ("experiment", pa.string()), ("spec_hash", pa.string()), ("graspsim_version", pa.string()),
    ("status", pa.string()), ("success", pa.bool_()), ("reason", pa.string()),
    ("lift_displacement_mm", pa.float64()), ("lift_rotation_deg", pa.float64()),
    *[(f"{d}_{m}", t) for d in DIRECTION_COLUMNS.values()
      for m, t in (("displacement_mm", pa.float64()), ("rotation_deg", pa.float64()),
                   ("held", pa.bool_()))],
    ("epsilon", pa.float64()), ("gws_volume", pa.float64()), ("force_closure", pa.bool_()),
    ("contact_points", pa.int64()), ("contacts_per_finger", pa.string()),
    ("total_normal_force_n", pa.float64()), ("accel_m_s2", pa.float64()),
    ("steps", pa.int64()), ("sim_time_s", pa.float64()), ("wall_time_s", pa.float64()),
    ("plan_source", pa.string()), ("plan_id", pa.string()), ("plan_file", pa.string()),
    ("replay", pa.string()), ("error", pa.string()),
]


def schema(parameters: tuple[str, ...] | list[str] = ()) -> pa.Schema:
    """The Parquet schema of an experiment sweeping ``parameters``."""
    params = [(f"param_{p}", pa.float64()) for p in sorted(parameters)]
    return pa.schema([*_BASE_FIELDS, *params, *_RESULT_FIELDS])


def key_columns(key, seed: int, context: dict) -> dict:
    """The key and provenance columns of a row."""
    row = {"key": key.id, "hand": key.hand, "object": key.object, "grasp_type": key.grasp_type,
           "seed_index": key.seed_index, "seed": seed,
           "experiment": context["experiment"], "spec_hash": context["spec_hash"],
           "graspsim_version": __version__, "error": ""}
    for name, value in key.params:
        row[f"param_{name}"] = float(value)
    return row


def result_row(key, seed: int, context: dict, result, hand, wall_time: float,
               timestep: float, plan_file: str = "", replay: str = "") -> dict:
    """One stored row from a TrialResult (``hand``: its HandSpec, to group links by finger;
    ``plan_file`` and ``replay``: the plan's file and the command that re-runs the row)."""
    row = key_columns(key, seed, context)
    finger_of = {}
    for finger in hand.fingers:
        for joint in hand.all_joints:
            if joint.name in finger.joints:
                finger_of[joint.child] = finger.name
        finger_of[finger.tip_link] = finger.name
    per_finger: dict[str, int] = {}
    for link, n in result.contacts_per_link.items():
        name = finger_of.get(link, "palm")
        per_finger[name] = per_finger.get(name, 0) + int(n)
    q = result.quality
    row.update({
        "status": "ok", "success": bool(result.success), "reason": result.reason or "",
        "lift_displacement_mm": result.lift_displacement * 1000.0,
        "lift_rotation_deg": float(result.lift_rotation),
        "epsilon": None if q is None or not q.force_closure else q.epsilon,
        "gws_volume": None if q is None else q.volume,
        "force_closure": None if q is None else q.force_closure,
        "contact_points": None if q is None else q.n_contacts,
        "contacts_per_finger": json.dumps(dict(sorted(per_finger.items()))),
        "total_normal_force_n": float(sum(result.normal_force_per_link.values())),
        "accel_m_s2": float(result.accel), "steps": int(result.steps),
        "sim_time_s": result.steps * timestep, "wall_time_s": float(wall_time),
        "plan_source": result.plan_source, "plan_id": result.plan_id, "plan_file": plan_file,
        "replay": replay,
    })
    for direction, col in DIRECTION_COLUMNS.items():
        d = result.directions.get(direction)
        row[f"{col}_displacement_mm"] = None if d is None else d.displacement * 1000.0
        row[f"{col}_rotation_deg"] = None if d is None else float(d.rotation)
        row[f"{col}_held"] = None if d is None else bool(d.held)
    return row


def failed_row(key, seed: int, context: dict, error: str, wall_time: float = 0.0) -> dict:
    """A row for a trial that raised or whose worker died."""
    return {**key_columns(key, seed, context), "status": "failed", "success": False,
            "reason": "error", "error": error, "wall_time_s": float(wall_time)}


def not_supported_row(key, seed: int, context: dict) -> dict:
    """A row for a combination the hand does not define (no such grasp type)."""
    return {**key_columns(key, seed, context), "status": "not_supported", "success": False,
            "reason": "not_supported"}


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class FolderLock:
    """One writer per output folder: ``FOLDER/.lock`` holds the writer's pid and host.

    A lock left by a process that no longer runs on this host (killed) is taken over.
    """

    def __init__(self, root: str | os.PathLike):
        self.path = Path(root) / LOCK
        self.held = False

    def acquire(self) -> FolderLock:
        """Take the lock or raise GraspSimError naming the process that holds it."""
        me = f"{os.getpid()} {socket.gethostname()}"
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                try:
                    pid_text, host = self.path.read_text().split()
                    pid = int(pid_text)
                except (OSError, ValueError):
                    pid, host = -1, ""
                if host == socket.gethostname() and pid > 0 and not _pid_alive(pid):
                    self.path.unlink(missing_ok=True)  # a writer that was killed left it
                    continue
                raise GraspSimError(
                    f"{self.path.parent}: another run (process {pid} on {host or '?'}) is "
                    f"writing here ({self.path}); wait for it, or delete the lock if it is "
                    f"gone") from None
            with os.fdopen(fd, "w") as f:
                f.write(me)
            self.held = True
            return self
        raise GraspSimError(f"{self.path}: cannot take the lock")

    def release(self) -> None:
        """Remove the lock file (idempotent)."""
        if self.held:
            self.path.unlink(missing_ok=True)
            self.held = False

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


class ResultsStore:
    """A results folder opened by one writer (``.lock``); commits rows as atomic part files."""

    def __init__(self, root: str | os.PathLike, manifest: dict, parameters: tuple[str, ...] = ()):
        self.root = Path(root)
        self.manifest = manifest
        self.schema = schema(parameters)
        self._locked = False
        self._next = 0

    # ------------------------------------------------------------------ lifecycle
    def open(self, force: bool = False) -> ResultsStore:
        """Lock the folder, check it holds this experiment (or is new), write the manifest.

        An existing folder of another experiment (different spec hash) is refused unless
        ``force``, which deletes its stored parts first.
        """
        self.root.mkdir(parents=True, exist_ok=True)
        self._lock()
        try:
            manifest_path = self.root / MANIFEST
            if manifest_path.is_file():
                old = json.loads(manifest_path.read_text())
                if old.get("spec_hash") != self.manifest["spec_hash"] and not force:
                    raise GraspSimError(
                        f"{self.root}: holds results of another experiment "
                        f"({old.get('name')!r}, spec hash {old.get('spec_hash')}, this one "
                        f"{self.manifest['spec_hash']}); use --force to replace them or "
                        f"choose another output folder")
                if old.get("spec_hash") != self.manifest["spec_hash"]:
                    self._clear()
            else:
                foreign = [p.name for p in self.root.iterdir() if p.name != LOCK]
                if foreign and not force:
                    raise GraspSimError(
                        f"{self.root}: not empty and not a results folder ({foreign[0]} ...); "
                        f"use --force or choose another output folder")
                if force:
                    self._clear()
            for tmp in self.root.glob(".part-*.tmp"):  # a write cut short by a kill
                tmp.unlink(missing_ok=True)
            _atomic_write(manifest_path, json.dumps(self.manifest, indent=1).encode())
            self._next = 1 + max((int(p.name.split("-")[1]) for p in self.parts()), default=0)
        except BaseException:
            self.close()
            raise
        return self

    def _clear(self) -> None:
        plans = sorted((self.root / "plans").glob("*.json"))  # searched plans of the old run
        for p in [*self.parts(), *plans, self.root / MANIFEST]:
            p.unlink(missing_ok=True)

    def _lock(self) -> None:
        self._lock_file = FolderLock(self.root).acquire()
        self._locked = True

    def close(self) -> None:
        """Release the lock (idempotent)."""
        if self._locked:
            self._lock_file.release()
            self._locked = False

    def __enter__(self) -> ResultsStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ data
    def parts(self) -> list[Path]:
        """The committed part files, in commit order."""
        return sorted(self.root.glob(PART_GLOB))

    def stored_keys(self) -> set[str]:
        """Keys of every committed row."""
        keys: set[str] = set()
        for part in self.parts():
            keys.update(pq.read_table(part, columns=["key"]).column("key").to_pylist())
        return keys

    def commit(self, rows: list[dict]) -> Path | None:
        """Write rows as one new part file (atomically); returns its path."""
        if not rows:
            return None
        if not self._locked:
            raise GraspSimError(f"{self.root}: store is not open for writing")
        table = pa.Table.from_pylist(rows, schema=self.schema)
        path = self.root / f"part-{self._next:06d}-{os.getpid()}.parquet"
        tmp = self.root / f".{path.name}.tmp"
        pq.write_table(table, tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
        _fsync_dir(self.root)
        self._next += 1
        return path


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read_manifest(root: str | os.PathLike) -> dict:
    """The ``_experiment.json`` of a results folder."""
    path = Path(root) / MANIFEST
    if not path.is_file():
        raise GraspSimError(f"{root}: not a results folder (no {MANIFEST}); "
                            f"write one with 'graspsim experiment run SPEC -o {root}'")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise GraspSimError(f"{path}: line {exc.lineno}: not valid JSON ({exc.msg})") from None


def read_results(root: str | os.PathLike):
    """Every stored trial of a results folder as a pandas DataFrame (one row per key)."""
    import pandas as pd

    read_manifest(root)
    parts = sorted(Path(root).glob(PART_GLOB))
    if not parts:
        raise GraspSimError(f"{root}: no stored trials yet")
    frame = pd.concat([pq.read_table(p).to_pandas() for p in parts], ignore_index=True)
    return frame.drop_duplicates("key", keep="last").reset_index(drop=True)
