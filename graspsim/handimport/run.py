"""`graspsim hands import`: the steps of an import, from a URDF file to a checked hand folder."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from graspsim.errors import GraspSimError, SpecError
from graspsim.handimport.glove import fitted_mapping
from graspsim.handimport.meshes import model_urdf, prepare_shapes, resolve_meshes
from graspsim.handimport.postures import alternatives, first_guesses, named_poses
from graspsim.handimport.refine import RefineConfig, refine_postures
from graspsim.handimport.roles import infer_frame
from graspsim.handimport.structure import check_structure
from graspsim.handimport.tree import flatten_mimics, read_tree
from graspsim.handimport.writer import GraspEntry, ImportedHand, hand_yaml
from graspsim.model.urdf import read_urdf
from graspsim.types import GRASP_TYPES

#: the posture search of a default import
DEFAULT_REFINE = RefineConfig()


@dataclass(frozen=True)
class ImportReport:
    """What an import wrote and found."""

    folder: Path
    hand_yaml: Path
    urdf: Path
    fingers: tuple[str, ...]
    grasps: dict[str, str]  # type -> how its posture was found
    mapping_before_m: float
    mapping_after_m: float
    shapes: dict[str, int]
    notes: tuple[str, ...]


def _refuse_overwrite(folder: Path, force: bool) -> None:
    target = folder / "hand.yaml"
    if target.exists() and not force:
        raise GraspSimError(f"{target}: exists (give --force to replace it)")
    if folder.exists() and not folder.is_dir():
        raise GraspSimError(f"{folder}: not a folder")


def import_hand(urdf: str | Path, folder: str | Path, name: str | None = None,
                grasp_types: Sequence[str] = GRASP_TYPES, collision: str = "mesh",
                force: bool = False, refine: RefineConfig | None = DEFAULT_REFINE,
                human: str = "human", progress: Callable[[str], None] | None = None
                ) -> ImportReport:
    """Import a URDF hand into ``folder`` (hand.yaml + hand.urdf + meshes/); ``refine=None``
    keeps the first-guess postures (no planner)."""
    from graspsim.hands import load_hand
    from graspsim.safety import atomic_output

    urdf, folder = Path(urdf), Path(folder)
    for g in grasp_types:
        if g not in GRASP_TYPES:
            raise SpecError("--grasp-types", g, f"unknown grasp type (known: {GRASP_TYPES})")
    _refuse_overwrite(folder, force)
    check_structure(urdf)
    model = flatten_mimics(resolve_meshes(read_urdf(urdf)))
    read_tree(model)  # no fingers, bad mimics: refused before anything is written
    name = name or folder.name
    folder.mkdir(parents=True, exist_ok=True)
    prepared, counts = prepare_shapes(model, collision, folder)
    shapes_note = (f"collision shapes as the URDF gives them ({counts['collision_meshes']} "
                   "meshes)" if collision == "mesh"
                   else f"collision meshes replaced by fitted primitives: "
                        f"{counts['primitives_fitted']}")
    text = model_urdf(prepared, f"Imported by graspsim from {urdf.name}; {shapes_note}.")
    with atomic_output(folder / "hand.urdf") as tmp:
        tmp.write_text(text)
    tree = read_tree(prepared)
    frame = infer_frame(tree, name)
    guesses = first_guesses(frame, tuple(grasp_types))
    mapping, before, after = fitted_mapping(frame, load_hand(human))
    mapping_how = (f"fitted by fingertip agreement with the {human} hand (as `map tune`) over "
                   f"its grasp postures: mean fingertip distance {before * 1000:.1f} -> "
                   f"{after * 1000:.1f} mm; fingers paired by name, joints by role")
    notes = []
    if not frame.spec.fingers or frame.thumb is None:
        notes.append("mapping: no thumb found, the thumb's glove channels are unused")
    grasps = {g: GraspEntry(p, c, "the first guess from the joint roles (the planner not run)")
              for g, (p, c) in guesses.items()}
    imported = ImportedHand(name, str(urdf), collision, shapes_note, tree, frame,
                            named_poses(frame), grasps, mapping, mapping_how, notes)
    target = folder / "hand.yaml"
    with atomic_output(target) as tmp:
        tmp.write_text(hand_yaml(imported))
    if refine is not None:
        imported.grasps = refine_postures(folder, guesses, refine, progress,
                                          alternatives(frame))
        with atomic_output(target) as tmp:
            tmp.write_text(hand_yaml(imported))
    hand = load_hand(folder)  # what `hands check` reads: refused here if it does not load
    if hand.mapping:
        from graspsim.mapping.joints import compile_mapping

        compile_mapping(hand)
    return ImportReport(folder, target, folder / "hand.urdf",
                        tuple(f.name for f in hand.fingers),
                        {g: e.how for g, e in imported.grasps.items()}, before, after, counts,
                        tuple(frame.notes) + tuple(notes))
