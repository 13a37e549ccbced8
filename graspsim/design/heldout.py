"""The held-out objects of a study: named ones, or a seeded set of generated household objects.

A generated set (``heldout: household: {count, seed, kinds}``) is written once into the
study's ``heldout_objects/<hash of those settings>/`` (clean OBJ shells from
``graspsim.scene.household``, imported as ``graspsim objects import --decompose vhacd`` does)
and reused on resume.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from graspsim.design.spec import DesignSpec

FOLDER = "heldout_objects"
DONE = "imported.json"


def _generate(spec: DesignSpec, root: Path) -> tuple[str, ...]:
    from graspsim.scene.household import household_set
    from graspsim.scene.household_files import write_household_set
    from graspsim.scene.importer import import_mesh
    from graspsim.sim.decompose import decomposer

    hh = spec.household
    folder = _folder(spec, root)
    rng = np.random.default_rng(hh["seed"])
    objects = household_set(rng, hh["count"], tuple(hh["kinds"]), prefix="heldout_")
    manifest = write_household_set(folder / "files", objects, rng, packagings=("obj",))
    names = []
    for entry in manifest["objects"]:
        out = folder / entry["name"]
        import_mesh(folder / "files" / entry["file"], entry["name"], entry["mass_kg"],
                    out_dir=out, grasp_types=tuple(entry["grasp_types"]), overwrite=True,
                    decompose=decomposer("vhacd"),
                    description=f"held-out {entry['kind']} of design study {spec.name}")
        names.append(str(out.resolve()))
    (folder / DONE).write_text(json.dumps(names, indent=1) + "\n")
    return tuple(names)


def _folder(spec: DesignSpec, root: Path) -> Path:
    text = json.dumps(spec.household, sort_keys=True)
    return root / FOLDER / hashlib.sha256(text.encode()).hexdigest()[:12]


def heldout_objects(spec: DesignSpec, root: str | Path) -> tuple[str, ...]:
    """The study's held-out objects (what load_object is given), generated on first use."""
    if spec.heldout_objects:
        return spec.heldout_objects
    if spec.household is None:
        return ()
    done = _folder(spec, Path(root)) / DONE
    if done.is_file():
        return tuple(json.loads(done.read_text()))
    return _generate(spec, Path(root))
