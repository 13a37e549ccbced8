"""Input fingerprints of an experiment: the contents of every file its trials read.

A trial's result depends on its key, the spec's fixed settings and the files it reads: its
hand's folder (hand.yaml, the URDF, meshes, ``pmd/``), its object's folder (object.yaml,
mesh, collision parts, URDF), the plan file it uses (``plan: library``: the hand's
``plans/<object>__<type>.json``, or its absence) and the graspsim version. Each of these is an
*input group* with a hash over (file name inside the group, content digest); a row's
``inputs_hash`` combines the groups of its (hand, object, grasp type) and the version. The
manifest keeps every group a stored row refers to, so a changed input is named file by file.

What tells "the same experiment, grown" from "another experiment" is
:func:`experiment_hash`: the spec without the lists that only add keys (hands, objects, grasp
types, seeds, sweep values).
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

from graspsim.errors import GraspSimError

#: Folders of a hand that are not read by every trial of the hand (plans are per key).
_HAND_EXCLUDES = ("plans",)
_CHUNK = 1 << 20


def _digest(data: bytes | str) -> str:
    if isinstance(data, str):
        data = data.encode()
    return hashlib.sha256(data).hexdigest()[:16]


def file_digest(path: str | os.PathLike) -> str:
    """The sha256 (16 hex digits) of a file's bytes."""
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            while block := f.read(_CHUNK):
                h.update(block)
    except OSError as exc:
        raise GraspSimError(f"{path}: cannot read this input file ({exc.strerror})") from None
    return h.hexdigest()[:16]


def folder_files(folder: Path, exclude: tuple[str, ...] = ()) -> dict[str, str]:
    """Every file under ``folder`` (hidden files, caches and ``exclude`` folders skipped):
    path relative to the folder -> digest."""
    out: dict[str, str] = {}
    for dirpath, dirnames, filenames in os.walk(folder):
        top = Path(dirpath) == folder
        dirnames[:] = sorted(d for d in dirnames if not d.startswith(".") and d != "__pycache__"
                             and not (top and d in exclude))
        for name in sorted(filenames):
            if name.startswith(".") or name.endswith(".pyc"):
                continue
            path = Path(dirpath) / name
            out[path.relative_to(folder).as_posix()] = file_digest(path)
    return out


@dataclass(frozen=True)
class InputGroup:
    """Files read together by a trial: one hand, one object or one plan (absent: no file)."""

    kind: str  # hand | object | plan
    name: str
    folder: str  # where the files live (absolute), for messages
    files: tuple[tuple[str, str], ...]  # (path relative to folder, digest); () = absent

    @property
    def hash(self) -> str:
        """A hash of the group's file names and contents (not of where the folder is)."""
        return _digest(json.dumps([self.kind, self.name, list(map(list, self.files))]))

    def to_dict(self) -> dict:
        """Plain JSON, as kept in the manifest."""
        return {"kind": self.kind, "name": self.name, "folder": self.folder,
                "files": dict(self.files)}

    @classmethod
    def from_dict(cls, data: dict) -> InputGroup:
        """The inverse of :meth:`to_dict`."""
        return cls(data["kind"], data["name"], data["folder"],
                   tuple(sorted(data.get("files", {}).items())))


def hand_group(hand) -> InputGroup:
    """A hand's folder: hand.yaml, its URDF and meshes, pmd/ (not plans/)."""
    folder = Path(hand.source).parent.resolve()
    files = folder_files(folder, _HAND_EXCLUDES)
    return InputGroup("hand", hand.name, str(folder), tuple(sorted(files.items())))


def object_group(obj) -> InputGroup:
    """An object's folder: object.yaml, mesh, collision parts, URDF."""
    folder = Path(obj.source).parent.resolve()
    return InputGroup("object", obj.name, str(folder), tuple(sorted(folder_files(folder).items())))


def plan_files(planner: str, hand, obj_name: str, grasp_type: str) -> list[Path]:
    """The files the spec's ``planner`` reads for one (hand, object, type), present or not.

    ``library`` and ``library+search``: the hand's plans/<object>__<type>.json (its absence
    means the rule plan or a search); ``rule`` reads no file and ``search`` writes its plans
    into the results folder (outputs of the run, covered by the spec's ``search:``).
    """
    if planner in ("library", "library+search"):
        from graspsim.sim.plan_file import plan_path

        return [plan_path(hand, obj_name, grasp_type)]
    return []


def plan_group(planner: str, hand, obj_name: str, grasp_type: str) -> InputGroup:
    """The plan input of one (hand, object, type): the files, or none when absent."""
    paths = plan_files(planner, hand, obj_name, grasp_type)
    name = f"{hand.name}/{obj_name}/{grasp_type}/{planner}"
    if not paths:
        return InputGroup("plan", name, "", ())
    folder = paths[0].resolve().parent
    files = tuple(sorted((p.name, file_digest(p)) for p in paths if p.is_file()))
    return InputGroup("plan", name, str(folder), files)


def experiment_hash(spec) -> str:
    """What makes two specs the same experiment: the spec minus the lists that only add keys.

    Name, fixed trial settings, plan source and search settings, and the names of the swept
    parameters (they shape every key); hands, objects, grasp types, seeds and sweep values
    only add keys.
    """
    data = {"name": spec.name, "trial": dict(sorted(spec.trial.items())), "plan": spec.plan,
            "sweep": sorted(spec.sweep)}
    if spec.search:
        data["search"] = dict(sorted(spec.search.items()))
    return _digest(json.dumps(data, sort_keys=True, separators=(",", ":")))


def _row_hash(hand: str, obj: str, plan: str, version: str) -> str:
    return _digest(json.dumps([hand, obj, plan, version]))


class Fingerprints:
    """The input groups of an experiment's keys and each key's ``inputs_hash``."""

    def __init__(self, spec, keys, version: str | None = None):
        import graspsim
        from graspsim.hands import load_hand
        from graspsim.scene import load_object

        self.version = version = version or graspsim.__version__
        self.groups: dict[str, InputGroup] = {}
        self.combos: dict[str, tuple[str, str, str, str]] = {}  # inputs_hash -> group hashes
        self._of_key: dict[str, str] = {}
        hands = {n: load_hand(spec.hands[n]) for n in {k.hand for k in keys}}
        objects = {n: load_object(spec.objects[n]) for n in {k.object for k in keys}}
        hand_hash = {n: self._add(hand_group(h)) for n, h in hands.items()}
        obj_hash = {n: self._add(object_group(o)) for n, o in objects.items()}
        per_case: dict[tuple[str, str, str], str] = {}
        for key in keys:
            case = (key.hand, key.object, key.grasp_type)
            if case not in per_case:
                plan = self._add(plan_group(spec.plan, hands[key.hand], key.object,
                                            key.grasp_type))
                combo = (hand_hash[key.hand], obj_hash[key.object], plan, version)
                per_case[case] = _row_hash(*combo)
                self.combos[per_case[case]] = combo
            self._of_key[key.id] = per_case[case]

    def _add(self, group: InputGroup) -> str:
        self.groups[group.hash] = group
        return group.hash

    def of(self, key_id: str) -> str:
        """The ``inputs_hash`` of one key."""
        return self._of_key[key_id]

    @property
    def by_key(self) -> dict[str, str]:
        """key id -> inputs_hash, for every key of the experiment."""
        return dict(self._of_key)

    def to_manifest(self, old: dict | None = None, keep: set[str] = frozenset()) -> dict:
        """The manifest's ``inputs``: these groups plus the old ones rows in ``keep`` use."""
        combos = {h: list(c) for h, c in self.combos.items()}
        groups = {h: g.to_dict() for h, g in self.groups.items()}
        old = old or {}
        for h in keep - set(combos):
            if h in old.get("combos", {}):
                combos[h] = old["combos"][h]
                for g in combos[h][:3]:
                    if g in old.get("groups", {}):
                        groups.setdefault(g, old["groups"][g])
        return {"graspsim_version": self.version, "combos": combos, "groups": groups}

    def changes(self, old: dict, stale: dict[str, str]) -> list[str]:
        """What changed for stored rows: ``stale`` maps key id -> the row's inputs_hash;
        ``old`` is the manifest's ``inputs``. Returns file paths (or a version change)."""
        out: list[str] = []
        for key_id, was in stale.items():
            now = self.combos[self._of_key[key_id]]
            before = old.get("combos", {}).get(was)
            if before is None:
                hand, obj, kind = json.loads(key_id)[:3]
                out.append(f"the inputs of {hand}/{obj}/{kind} (not recorded in this folder)")
                continue
            if before[3] != now[3]:
                out.append(f"graspsim {before[3]} -> {now[3]}")
            for b, n in zip(before[:3], now[:3], strict=True):
                if b != n:
                    out.extend(_file_changes(old.get("groups", {}).get(b), self.groups[n]))
        return list(dict.fromkeys(out))


def _file_changes(before: dict | None, now: InputGroup) -> list[str]:
    """Paths of the files that differ between a recorded group and the current one."""
    if before is None:
        return [now.folder or now.name]
    old = before.get("files", {})
    new = dict(now.files)
    folder = Path(now.folder or before.get("folder") or ".")
    if not new and old:  # a plan file removed
        return [str(Path(before.get("folder", "")) / n) for n in sorted(old)]
    names = sorted(n for n in set(old) | set(new) if old.get(n) != new.get(n))
    return [str(folder / n) for n in names] or [str(folder)]
