"""``graspsim objects ...``: list, import, render and rebuild objects."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from graspsim.cli._numbers import nonnegative_int, positive_float, positive_int
from graspsim.cli._outputs import add_force_arg, claims_outputs
from graspsim.errors import SpecError
from graspsim.model.text import json_text


def _summary(spec) -> dict:
    return {
        "name": spec.name,
        "grasp_types": list(spec.grasp_types),
        "mass": spec.mass,
        "size": [round(v, 6) for v in spec.size],
        "shape": spec.shape_type,
        "max_radius": round(spec.max_radius, 6),
        "friction": list(spec.friction),
        "urdf": str(spec.urdf_path),
    }


def _list(args: argparse.Namespace) -> int:
    from graspsim.scene.spec import list_objects, load_object

    rows = [_summary(load_object(n)) for n in list_objects()]
    if args.json:
        keys = ("name", "grasp_types", "mass", "size")
        print(json_text([{k: r[k] for k in keys} for r in rows]))
        return 0
    print(f"{'name':<12} {'shape':<9} {'size (mm)':<18} {'mass (kg)':>9}  grasp types")
    for r in rows:
        size = " x ".join(f"{v * 1000:.0f}" for v in r["size"])
        print(f"{r['name']:<12} {r['shape']:<9} {size:<18} {r['mass']:>9.3f}  "
              f"{', '.join(r['grasp_types'])}")
    return 0


def _show(args: argparse.Namespace) -> int:
    from graspsim.scene.spec import load_object

    spec = load_object(args.name)
    info = {**_summary(spec), "com": list(spec.com), "inertia": spec.inertia.tolist(),
            "rest_pose": {"xyz": list(spec.rest_pose[0]), "quat_xyzw": list(spec.rest_pose[1])},
            "source": str(spec.source), "description": spec.description}
    if args.json:
        print(json_text(info))
    else:
        for key, value in info.items():
            print(f"{key:<12} {value}")
    return 0


def _import(args: argparse.Namespace) -> int:
    import numpy as np

    from graspsim.scene.importer import import_mesh
    from graspsim.sim.decompose import decomposer

    decompose = decomposer(args.decompose, np.random.default_rng(args.seed))
    keep = args.decompose == "none"
    out_dir = args.output or Path("objects") / args.name  # a user folder, never the package
    if str(args.mesh).lower().endswith(".urdf"):  # URDF + meshes: mass and friction from it
        from graspsim.scene.urdf_import import import_urdf_object

        spec, notes = import_urdf_object(args.mesh, args.name, args.mass, out_dir=out_dir,
                                         overwrite=args.force, decompose=decompose,
                                         grasp_types=tuple(args.grasp_type or ()),
                                         allow_concave=keep)
    elif args.mass is None:
        raise SpecError("--mass", None, "give the object's mass in kg (a URDF may carry it)")
    else:
        spec, notes = import_mesh(args.mesh, args.name, args.mass, scale=args.scale,
                                  out_dir=out_dir, grasp_types=tuple(args.grasp_type or ()),
                                  overwrite=args.force, decompose=decompose, allow_concave=keep)
    parts = len(spec.collision) or 1
    if args.json:
        print(json_text({**_summary(spec), "notes": list(notes), "folder": str(spec.folder),
                         "decompose": args.decompose, "collision_parts": parts}))
    else:
        print(f"wrote {spec.folder} ({'; '.join(notes)})")
        print(f"  collision: {parts} convex part(s)")
        print(f"  mass {spec.mass:g} kg, size {' x '.join(f'{v:.4g}' for v in spec.size)} m, "
              f"URDF {spec.urdf_path}")
    return 0


@claims_outputs("output")
def _render(args: argparse.Namespace) -> int:
    from graspsim.scene.spec import load_object
    from graspsim.sim.render import object_picture, panel, write_png

    if args.width < 160 or args.height < 160:
        raise SpecError(args.output, "--width/--height", "at least 160 pixels each")
    spec = load_object(args.name)
    size = " x ".join(f"{v * 1000:.0f}" for v in spec.size)
    title = f"{spec.name} | {spec.shape_type} | {size} mm | {spec.mass:g} kg"
    out = write_png(args.output, panel(object_picture(spec), args.width, args.height, title))
    print(f"wrote {out}")
    return 0


def _build(args: argparse.Namespace) -> int:
    from graspsim.scene.spec import list_objects, load_object
    from graspsim.scene.urdf import object_urdf_text, write_object_urdf

    stale = []
    for name in args.names or list_objects():
        spec = load_object(name, write_urdf=False)
        if not spec.generated_urdf:
            continue
        current = spec.urdf_path.read_text() if spec.urdf_path.is_file() else None
        if current != object_urdf_text(spec):
            stale.append(spec.name)
            if not args.check:
                write_object_urdf(spec)
    verb = "stale" if args.check else "rewrote"
    print(f"{verb}: {', '.join(stale)}" if stale else "all object URDFs up to date",
          file=sys.stderr if args.check and stale else sys.stdout)
    if stale and not args.check:
        for name in stale:
            print(f"wrote {load_object(name, write_urdf=False).urdf_path}")
    return 1 if args.check and stale else 0


#: The kinds ``graspsim paths`` reports, with the file that marks one entry.
PATH_KINDS = {"models": "hand.yaml", "objects": "object.yaml", "classifiers": "manifest.json"}


def _paths(args: argparse.Namespace) -> int:
    from graspsim.assets import find_all, search_path

    out = {}
    for kind, marker in PATH_KINDS.items():
        found = find_all(kind, marker)
        out[kind] = [{"origin": origin, "folder": str(folder), "exists": folder.is_dir(),
                      "names": sorted(n for n, p in found.items() if p.parent.parent == folder)}
                     for origin, folder in search_path(kind)]
    if args.json:
        print(json_text(out))
        return 0
    print("search path: GRASPSIM_PATH folders, then ./models ./objects ./classifiers, then "
          "shipped (first match wins)")
    for kind, entries in out.items():
        print(f"{kind}:")
        for e in entries:
            state = ", ".join(e["names"]) if e["names"] else (
                "(none)" if e["exists"] else "(no such folder)")
            print(f"  {e['origin']:<14} {e['folder']}\n  {'':<14} {state}")
    return 0


def register(subparsers) -> None:
    """Add the ``objects`` command and its sub-commands, and ``paths``."""
    p = subparsers.add_parser("paths", help="where hands, objects and classifiers are found",
                              description="Print the search path of each kind of data "
                                          "(GRASPSIM_PATH, ./models etc., shipped) and the "
                                          "names found in each folder.")
    p.add_argument("--json", action="store_true", help="print JSON only")
    p.set_defaults(func=_paths)

    p = subparsers.add_parser("objects", help="list, import and render graspable objects",
                              description="The object library: objects/<name>/object.yaml.")
    sub = p.add_subparsers(dest="objects_command", metavar="SUBCOMMAND")

    q = sub.add_parser("list", help="list shipped objects")
    q.add_argument("--json", action="store_true",
                   help="JSON list of {name, grasp_types, mass, size}")
    q.set_defaults(func=_list)

    q = sub.add_parser("show", help="validate one object and print its properties")
    q.add_argument("name", help="object name, folder or object.yaml path")
    q.add_argument("--json", action="store_true", help="print JSON only")
    q.set_defaults(func=_show)

    q = sub.add_parser("import", help="check a mesh, decompose it if concave, write an object",
                       description="Import a .obj/.stl/.ply mesh (or a single-link URDF with "
                       "its meshes) as an object folder.")
    q.add_argument("mesh", help="mesh file (.obj, .stl, .ply) or object URDF (.urdf)")
    q.add_argument("--name", required=True, help="object name (folder name)")
    q.add_argument("--mass", type=positive_float, help="mass in kg (required for a mesh; a URDF's "
                   "<inertial> mass otherwise)")
    q.add_argument("--scale", type=positive_float, default=1.0,
                   help="factor to metres (0.001 for mm)")
    q.add_argument("--grasp-type", action="append", help="a grasp type it suits (repeatable)")
    q.add_argument("-o", "--output",
                   help="output folder (default ./objects/NAME, found by name from this folder)")
    q.add_argument("--force", action="store_true", help="replace an existing object folder")
    q.add_argument("--decompose", choices=("none", "vhacd", "coacd"), default="vhacd",
                   help="convex decomposition of a concave mesh: vhacd (default, PyBullet's "
                   "V-HACD), coacd (needs the coacd package) or none (one part: PyBullet "
                   "collides with the convex hull)")
    q.add_argument("--seed", type=nonnegative_int, default=0,
                   help="seed of CoACD's search (same seed, same parts)")
    q.add_argument("--json", action="store_true", help="print the result as JSON")
    q.set_defaults(func=_import)

    q = sub.add_parser("render", help="render an object on the table to a PNG (tiny renderer)")
    q.add_argument("name", help="object name or path")
    q.add_argument("-o", "--output", required=True, help="PNG file to write")
    add_force_arg(q, "an existing PNG")
    q.add_argument("--width", type=positive_int, default=640, help="image width in pixels")
    q.add_argument("--height", type=positive_int, default=480, help="image height in pixels")
    q.set_defaults(func=_render)

    q = sub.add_parser("build", help="regenerate object URDFs from their object.yaml")
    q.add_argument("names", nargs="*", help="objects (default: all shipped)")
    q.add_argument("--check", action="store_true", help="only report stale URDFs (exit 1)")
    q.set_defaults(func=_build)
