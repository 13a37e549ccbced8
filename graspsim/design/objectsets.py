"""A study's object sets: named objects, or seeded draws of generated household objects.

A generated set (``objective: household: {count, seed, kinds}`` for training, ``heldout:
household: ...`` for the finalists) is written once into the study's
``training_objects/<hash>/`` or ``heldout_objects/<hash>/`` (clean OBJ shells from
``graspsim.scene.household``, imported as ``graspsim objects import --decompose vhacd`` does)
and reused on resume. Training objects are named ``train_*``, held-out ones ``heldout_*``; the
spec refuses two draws that share an object (``graspsim.design.draws.shared_objects``).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from graspsim.design.draws import ROLES, drawn_objects
from graspsim.design.spec import DesignSpec

DONE = "imported.json"


def _folder(settings: dict, root: Path, role: str) -> Path:
    text = json.dumps(settings, sort_keys=True)
    return root / ROLES[role][0] / hashlib.sha256(text.encode()).hexdigest()[:12]


def _generate(spec: DesignSpec, settings: dict, root: Path, role: str) -> tuple[str, ...]:
    from graspsim.scene.household_files import write_household_set
    from graspsim.scene.importer import import_mesh
    from graspsim.sim.decompose import decomposer

    folder = _folder(settings, root, role)
    rng = np.random.default_rng(settings["seed"])
    objects = drawn_objects(settings, role, rng)
    manifest = write_household_set(folder / "files", objects, rng, packagings=("obj",))
    names = []
    for entry in manifest["objects"]:
        out = folder / entry["name"]
        import_mesh(folder / "files" / entry["file"], entry["name"], entry["mass_kg"],
                    out_dir=out, grasp_types=tuple(entry["grasp_types"]), overwrite=True,
                    decompose=decomposer("vhacd"),
                    description=f"{role} {entry['kind']} of design study {spec.name}")
        names.append(str(out.resolve()))
    (folder / DONE).write_text(json.dumps(names, indent=1) + "\n")
    return tuple(names)


def _generated(spec: DesignSpec, settings: dict | None, root: str | Path,
               role: str) -> tuple[str, ...]:
    if settings is None:
        return ()
    done = _folder(settings, Path(root), role) / DONE
    if done.is_file():
        return tuple(json.loads(done.read_text()))
    return _generate(spec, settings, Path(root), role)


def training_objects(spec: DesignSpec, root: str | Path) -> tuple[str, ...]:
    """The study's training objects: the named ones, then the generated draw (made once)."""
    return (*spec.objects, *_generated(spec, spec.training_household, root, "training"))


def heldout_objects(spec: DesignSpec, root: str | Path) -> tuple[str, ...]:
    """The study's held-out objects (what load_object is given), generated on first use."""
    if spec.heldout_objects:
        return spec.heldout_objects
    return _generated(spec, spec.household, root, "heldout")
