"""The results store: one Parquet row per trial, committed in small part files.

A results folder holds ``_experiment.json`` (the spec, its hash, the graspsim version, the
schema), ``part-NNNNNN-PID.parquet`` files and, while a run writes, ``.lock``. A part is
written to a hidden temporary file, fsynced and renamed into place, so a part either exists
whole or not at all: the folder listing is the index of what is stored, a ``kill -9`` loses
only the trials in flight, and a re-run skips every key already stored. The leading ``_``
and ``.`` keep pyarrow from reading the manifest and lock as data, so
``pandas.read_parquet(FOLDER)`` reads every stored trial.

A folder is one experiment, provably: the manifest holds the ``experiment_hash`` (the spec
minus the lists that only add keys, ``inputs.experiment_hash``) and the input fingerprints;
every part carries the experiment hash (Parquet metadata and a column) and every row the
``inputs_hash`` of the files it read. Opening a folder refuses a part of another experiment
in one line naming it, moves a corrupt part (truncated, 0 bytes, not Parquet) aside as
``_part-....parquet.corrupt`` (its trials run again, with a note) and keeps one row of a
key stored twice; :meth:`ResultsStore.commit` never writes a stored key again.

Schema (one row per trial; units in the column names):

====================================  ======================================================
``key``                               canonical key string (hand, object, type, seed, params)
``hand``, ``object``, ``grasp_type``  the key's names
``seed_index``                        the spec's seed index; ``seed``: the derived trial seed
``param_<name>``                      one float column per swept parameter
``experiment``, ``spec_hash``,        which experiment (its name, the hash of the whole spec
``graspsim_version``                  that wrote the row) and which code
``experiment_hash``                   what makes specs one experiment, grown or not
                                      (``inputs.experiment_hash``); the same in every row
``inputs_hash``                       the contents of the row's input files (hand, object,
                                      plan, graspsim version: ``inputs.Fingerprints``)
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
                                      (a library plan, or a searched one in ``_plans/``)
``replay``                            the one ``graspsim trial`` command that re-runs the row
``error``                             error text of a failed row, else ``""``
====================================  ======================================================
"""

from __future__ import annotations

import json
import os
import socket
import sys
from dataclasses import dataclass
from pathlib import Path

import pyarrow as pa

from graspsim import __version__
from graspsim.errors import GraspSimError
from graspsim.experiments.parts import (
    META_EXPERIMENT,
    META_SPEC,
    CorruptPart,
    ForeignPart,
    check_part,
    fsync_dir,
    move_aside,
    read_part,
    write_part,
)
from graspsim.safety import remove_stale_empty_lock

MANIFEST = "_experiment.json"
#: the searched plans of the run (experiments/planning.py); "_" keeps pyarrow from reading them
PLANS_DIR = "_plans"
LOCK = ".lock"
PART_GLOB = "part-*.parquet"
#: Disturbance directions as column prefixes.
DIRECTION_COLUMNS: dict[str, str] = {"+x": "px", "-x": "mx", "+y": "py", "-y": "my",
                                     "+z": "pz", "-z": "mz"}
STATUSES = ("ok", "not_supported", "failed")
#: An unreadable (empty) lock older than this was left by a writer killed while taking it.

_BASE_FIELDS: list[tuple[str, pa.DataType]] = [
    ("key", pa.string()), ("hand", pa.string()), ("object", pa.string()),
    ("grasp_type", pa.string()), ("seed_index", pa.int64()), ("seed", pa.int64()),
]
_RESULT_FIELDS: list[tuple[str, pa.DataType]] = [
    ("experiment", pa.string()), ("spec_hash", pa.string()), ("graspsim_version", pa.string()),
    ("experiment_hash", pa.string()), ("inputs_hash", pa.string()),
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


def schema(parameters: tuple[str, ...] | list[str] = (), engine: bool = False) -> pa.Schema:
    """The Parquet schema of an experiment sweeping ``parameters`` (``engine``: its rows name
    their physics engine, an experiment run in more than one or not in the default)."""
    params = [(f"param_{p}", pa.float64()) for p in sorted(parameters)]
    engines = [("engine", pa.string())] if engine else []
    return pa.schema([*_BASE_FIELDS, *params, *engines, *_RESULT_FIELDS])


def key_columns(key, seed: int, context: dict) -> dict:
    """The key and provenance columns of a row."""
    row = {"key": key.id, "hand": key.hand, "object": key.object, "grasp_type": key.grasp_type,
           "seed_index": key.seed_index, "seed": seed,
           "experiment": context["experiment"], "spec_hash": context["spec_hash"],
           "graspsim_version": __version__, "error": "",
           "experiment_hash": context.get("experiment_hash"),
           "inputs_hash": context.get("inputs_hash")}
    for name, value in key.params:
        row[f"param_{name}"] = float(value)
    row["engine"] = key.engine  # stored when the schema has the column
    return row


def result_row(key, seed: int, context: dict, result, hand, wall_time: float,
               timestep: float, plan_file: str = "", replay: str = "") -> dict:
    """One stored row from a TrialResult (``hand``: its HandSpec, to group links by finger;
    ``plan_file`` and ``replay``: the plan's file and the command that re-runs the row)."""
    row = key_columns(key, seed, context)
    finger_of = {link: finger for link, (finger, _) in hand.finger_chains().items()}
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
                if pid == -1 and remove_stale_empty_lock(self.path):
                    continue  # a writer killed before writing its pid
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


@dataclass(frozen=True)
class StoredRow:
    """Where a stored key lives and what the runner needs to know of it."""

    part: Path
    inputs_hash: str | None
    status: str


class ResultsStore:
    """A results folder opened by one writer (``.lock``); commits rows as atomic part files.

    ``open`` checks the folder holds this experiment (its ``experiment_hash``), moves corrupt
    parts aside, refuses foreign ones and drops duplicate keys; ``rows`` then maps every
    stored key to its part, input hash and status, and ``notes`` says what was repaired.
    """

    def __init__(self, root: str | os.PathLike, manifest: dict, parameters: tuple[str, ...] = (),
                 engine: bool = False):
        self.root = Path(root)
        self.manifest = manifest
        self.schema = schema(parameters, engine)
        self.previous: dict | None = None  # the manifest found in the folder
        self.rows: dict[str, StoredRow] = {}
        self.notes: list[str] = []
        self._locked = False
        self._next = 0

    @property
    def experiment(self) -> str | None:
        """The experiment hash every part of this folder carries."""
        return self.manifest.get("experiment_hash")

    # ------------------------------------------------------------------ lifecycle
    def open(self, force: bool = False, expected: dict[str, str] | None = None) -> ResultsStore:
        """Lock the folder, check it holds this experiment (or is new), scan its parts.

        An existing folder of another experiment (another experiment hash) is refused unless
        ``force``, which deletes its stored parts first. ``expected`` (key id -> inputs
        hash): a part holding a key not in it is refused. A new folder gets its manifest
        now; an existing one when the caller is satisfied (:meth:`write_manifest`).
        """
        self._make_folder()
        self._lock()
        try:
            fresh = self._check_manifest(force)
            for tmp in self.root.glob(".part-*.tmp"):  # a write cut short by a kill
                tmp.unlink(missing_ok=True)
            self._scan(expected)
            if fresh:
                self.write_manifest()
            self._next = 1 + max((int(p.name.split("-")[1]) for p in self.parts()
                                  if p.name.split("-")[1].isdigit()), default=0)
        except BaseException:
            self.close()
            raise
        return self

    def _make_folder(self) -> None:
        if self.root.exists() and not self.root.is_dir():
            raise GraspSimError(f"{self.root}: is a file, not a results folder; choose a folder")
        try:
            self.root.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise GraspSimError(f"{self.root}: cannot create the results folder "
                                f"({exc.strerror})") from None
        if not os.access(self.root, os.W_OK | os.X_OK):
            raise GraspSimError(f"{self.root}: not writable; choose another output folder")

    def _check_manifest(self, force: bool) -> bool:
        """Whether the folder is new (or replaced); raises when it holds another experiment."""
        path = self.root / MANIFEST
        if not path.is_file():
            foreign = [p.name for p in self.root.iterdir() if p.name != LOCK]
            if foreign and not force:
                raise GraspSimError(
                    f"{self.root}: not empty and not a results folder ({foreign[0]} ...); "
                    f"use --force or choose another output folder")
            if force:
                self._clear()
            return True
        try:
            old = read_manifest(self.root)
        except GraspSimError as exc:
            if not force:
                raise GraspSimError(f"{exc}; use --force to start over or choose another "
                                    f"output folder") from None
            self._clear()
            return True
        mine = self.experiment
        if old.get("experiment_hash") != mine:
            if force:
                self._clear()
                return True
            if old.get("experiment_hash") is None:
                raise GraspSimError(
                    f"{self.root}: written by graspsim {old.get('graspsim_version', '?')}, "
                    f"which kept no input fingerprints; use --force to run it again from the "
                    f"start, or choose another output folder")
            raise GraspSimError(
                f"{self.root}: holds results of another experiment ({old.get('name')!r}, "
                f"experiment hash {old.get('experiment_hash')}, this one {mine}: the name, "
                f"trial settings, planner or swept parameters differ); use --force to replace "
                f"them or choose another output folder")
        self.previous = old
        return False

    def _clear(self) -> None:
        plans = sorted((self.root / PLANS_DIR).glob("*.json"))  # searched plans of the old run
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

    # ------------------------------------------------------------------ scanning
    def _scan(self, expected: dict[str, str] | None) -> None:
        """Read every part: corrupt ones aside, foreign ones refused, duplicates dropped."""
        self.rows = {}
        seen: dict[str, list[tuple[Path, int, str | None, str]]] = {}
        for stray in self.root.glob("*.parquet"):
            if not stray.match(PART_GLOB):
                raise ForeignPart(stray, "not a part of this results folder (parts are named "
                                         "part-NNNNNN-PID.parquet)")
        for part in self.parts():
            try:
                table = read_part(part)
            except CorruptPart as exc:
                aside = move_aside(part)
                self.notes.append(f"moved aside a corrupt part, {part.name} "
                                  f"({str(exc).split('(', 1)[-1].rstrip(')')}), as {aside.name}; "
                                  f"its trials run again")
                continue
            check_part(part, table, self.schema, self.experiment)
            keys = table.column("key").to_pylist()
            if expected is not None:
                outside = [k for k in keys if k not in expected]
                if outside:
                    raise ForeignPart(part, f"holds {len(outside)} trial(s) this spec does not "
                                            f"list (e.g. {outside[0]})",
                                      "a larger version of this experiment wrote them: run "
                                      "that spec, or choose another output folder")
            columns = zip(keys, table.column("inputs_hash").to_pylist(),
                          table.column("status").to_pylist(), strict=True)
            for index, (key, inputs, status) in enumerate(columns):
                seen.setdefault(key, []).append((part, index, inputs, status))
        drop: dict[Path, set[int]] = {}
        for key, found in seen.items():
            best = max(range(len(found)), key=lambda i: (
                expected is not None and found[i][2] == expected.get(key),
                found[i][3] != "failed", -i))
            part, _, inputs, status = found[best]
            self.rows[key] = StoredRow(part, inputs, status)
            for i, (other, index, _, _) in enumerate(found):
                if i != best:
                    drop.setdefault(other, set()).add(index)
        if drop:
            for part, indices in drop.items():
                self._rewrite(part, indices)
            self.notes.append(f"dropped {sum(map(len, drop.values()))} duplicate row(s) of "
                              f"keys stored twice ({', '.join(sorted(p.name for p in drop))})")

    def _rewrite(self, part: Path, drop: set[int]) -> None:
        """Rewrite a part without the rows at ``drop`` (atomically; an emptied part goes)."""
        table = read_part(part)
        keep = [i for i in range(table.num_rows) if i not in drop]
        if not keep:
            part.unlink()
            fsync_dir(self.root)
        else:
            write_part(part, table.take(keep), table.schema.metadata or {})

    def retire(self, keys: set[str]) -> int:
        """Remove stored rows before their trials run again; returns how many were removed."""
        parts = {self.rows[k].part for k in keys if k in self.rows}
        removed = 0
        for part in sorted(parts):
            column = read_part(part).column("key").to_pylist()
            drop = {i for i, k in enumerate(column) if k in keys}
            removed += len(drop)
            self._rewrite(part, drop)
        for key in keys:
            self.rows.pop(key, None)
        return removed

    # ------------------------------------------------------------------ data
    def parts(self) -> list[Path]:
        """The committed part files, in commit order."""
        return sorted(self.root.glob(PART_GLOB))

    def stored_keys(self) -> set[str]:
        """Keys of every committed row."""
        return set(self.rows)

    def write_manifest(self, manifest: dict | None = None) -> None:
        """Write ``_experiment.json`` (atomically)."""
        if manifest is not None:
            self.manifest = manifest
        _atomic_write(self.root / MANIFEST, json.dumps(self.manifest, indent=1).encode())

    def commit(self, rows: list[dict]) -> Path | None:
        """Write rows as one new part file (atomically); returns its path.

        A key already stored (or repeated in ``rows``) is never written again: such rows are
        dropped, with a note.
        """
        if not self._locked:
            raise GraspSimError(f"{self.root}: store is not open for writing")
        fresh, seen = [], set()
        for row in rows:
            if row["key"] in self.rows or row["key"] in seen:
                self.notes.append(f"did not store {row['key']} again (already stored)")
                continue
            seen.add(row["key"])
            fresh.append({**row, "experiment_hash": self.experiment})
        if not fresh:
            return None
        table = pa.Table.from_pylist(fresh, schema=self.schema)
        path = self.root / f"part-{self._next:06d}-{os.getpid()}.parquet"
        meta = {META_EXPERIMENT: str(self.experiment).encode(),
                META_SPEC: str(self.manifest.get("spec_hash")).encode()}
        write_part(path, table, meta)
        for row in fresh:
            self.rows[row["key"]] = StoredRow(path, row.get("inputs_hash"), row["status"])
        self._next += 1
        return path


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
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise GraspSimError(f"{path}: line {exc.lineno}: not valid JSON ({exc.msg}); a run "
                            f"cut short? 'experiment run ... --force' starts the folder over")\
            from None
    except (OSError, UnicodeDecodeError) as exc:
        raise GraspSimError(f"{path}: cannot read it ({exc})") from None
    if not isinstance(data, dict):
        raise GraspSimError(f"{path}: expected a JSON object")
    return data


def read_results(root: str | os.PathLike, notes: list[str] | None = None):
    """Every stored trial of a results folder as a pandas DataFrame (one row per key).

    A corrupt or foreign part is refused in one line; a key stored twice is read once (its
    first ``ok`` copy, as a resumed run keeps it; the first copy when none ran), and said so:
    appended to ``notes``, or printed on stderr when none is given.
    """
    import pandas as pd

    manifest = read_manifest(root)
    parts = sorted(Path(root).glob(PART_GLOB))
    if not parts:
        raise GraspSimError(f"{root}: no stored trials yet")
    params = tuple(c.removeprefix("param_") for c in manifest.get("schema", [])
                   if c.startswith("param_"))
    want = schema(params, "engine" in manifest.get("schema", []))
    tables = []
    for part in parts:
        try:
            table = read_part(part)
        except CorruptPart as exc:
            raise GraspSimError(f"{exc}; 'graspsim experiment run' on this folder moves it "
                                f"aside and runs its trials again") from None
        if "experiment_hash" not in manifest:  # a folder from before experiment hashes
            want = pa.schema([f for f in want if f.name not in ("experiment_hash",
                                                                 "inputs_hash")])
        check_part(part, table, want, manifest.get("experiment_hash"),
                   manifest.get("spec_hash"))
        tables.append(table.replace_schema_metadata(None).to_pandas())
    frame = pd.concat(tables, ignore_index=True)
    twice = int(frame["key"].duplicated().sum())
    if twice:
        text = (f"{root}: {twice} key(s) are stored twice; each is read once (its first "
                f"copy that ran); 'graspsim experiment run' on this folder removes the copies")
        if notes is None:
            print(f"note: {text}", file=sys.stderr)
        else:
            notes.append(text)
    frame.attrs["store_notes"] = [] if notes is None else list(notes)
    ran_first = frame.assign(_failed=frame["status"] != "ok").sort_values(
        "_failed", kind="stable")
    kept = ran_first.drop_duplicates("key", keep="first").sort_index()
    return kept.drop(columns="_failed").reset_index(drop=True)
