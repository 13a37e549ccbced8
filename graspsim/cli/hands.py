"""`graspsim hands …`: list, build, check, render and import hands."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from graspsim.cli._numbers import finite_float, positive_float, positive_int
from graspsim.cli._outputs import add_force_arg, claims_outputs
from graspsim.errors import SpecError
from graspsim.model.text import json_text


def _inspect():
    from graspsim.sim import inspect  # pybullet comes in quietly through graspsim.sim.bullet

    return inspect


def list_rows() -> list[dict]:
    """One row per hand on the search path, by the name it is found by: its summary, or
    ``error`` for a hand.yaml that does not load (listed, not fatal), and ``declared_name``
    when its hand.yaml names it otherwise (``./models/dup`` saying ``name: bh3``)."""
    from graspsim.errors import GraspSimError
    from graspsim.hands import list_hands, load_hand

    rows = []
    for name in list_hands():
        try:
            row = load_hand(name).summary()
        except GraspSimError as exc:
            rows.append({"name": name, "error": str(exc)})
            continue
        declared = row["name"]
        row["name"] = name
        if declared != name:
            row["declared_name"] = declared
        rows.append(row)
    return rows


def _list(args: argparse.Namespace) -> int:
    rows = list_rows()
    if args.json:
        print(json_text(rows))
        return 0
    print(f"{'name':<12} {'dof':>4} {'joints':>7}  fingers")
    for r in rows:
        if "error" in r:
            print(f"{r['name']:<12} {'-':>4} {'-':>7}  broken: {r['error']}")
            continue
        line = f"{r['name']:<12} {r['dof']:>4} {r['joints']:>7}  {', '.join(r['fingers'])}"
        if "declared_name" in r:
            line += f"  (its hand.yaml says name: {r['declared_name']})"
        print(line)
    return 0


def _build(args: argparse.Namespace) -> int:
    from graspsim.hands import load_hand
    from graspsim.hands.human import write_human_model
    from graspsim.hands.urdf import write_urdf

    human_params = {k: v for k, v in (("hand_length", args.hand_length),
                                      ("alpha_deg", args.alpha), ("gamma_deg", args.gamma))
                    if v is not None}
    if args.bone_lengths:
        try:
            human_params["bone_lengths"] = json.loads(Path(args.bone_lengths).read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise SpecError(args.bone_lengths, None, f"cannot read bone lengths: {exc}") from None
    if getattr(args, "bones", None):
        from graspsim.estimate.personal import human_params_from_subject, load_subject

        human_params.update(human_params_from_subject(load_subject(args.bones)))
    if args.hand == "human" and human_params:
        out = Path(args.output or "models/human")
        path = write_human_model(out, **human_params)
        print(f"wrote {path} and {path.parent / 'hand.urdf'}")
        return 0
    if human_params:
        raise SpecError(args.hand, "--hand-length", "human parameters apply to `human` only")
    if args.synergies is not None:
        return _build_synergy_hand(args)
    hand = load_hand(args.hand, write_urdf=False)  # written below, once the mapping is checked
    if hand.mapping:  # refused here as in `hands check`: a bad mapping is not built
        from graspsim.mapping.joints import compile_mapping

        compile_mapping(hand)
    if not hand.generated:
        print(f"{hand.name}: references the external URDF {hand.urdf_path}; nothing to build")
        return 0
    from graspsim.safety import atomic_output

    text = write_urdf(hand)
    target = hand.urdf_path
    if args.output:
        out = Path(args.output)
        out.mkdir(parents=True, exist_ok=True)
        with atomic_output(out / "hand.yaml") as tmp:
            tmp.write_text(hand.source.read_text())
        target = out / "hand.urdf"
    with atomic_output(target) as tmp:  # never a half-written URDF under the final name
        tmp.write_text(text)
    print(f"wrote {target}")
    return 0


def _build_synergy_hand(args: argparse.Namespace) -> int:
    from graspsim.hands import load_hand
    from graspsim.hands.synergy_build import write_synergy_hand
    from graspsim.pmd.basis import load_basis
    from graspsim.pmd.teleop import basis_folder

    if not args.output:
        raise SpecError(args.hand, "--synergies", "give the new hand's folder with -o")
    hand = load_hand(args.hand)
    basis = load_basis(args.basis or basis_folder(hand))
    variant = write_synergy_hand(hand, basis, args.synergies, args.output, args.force)
    print(f"wrote {variant.source} and {variant.urdf_path}: {hand.name} driven by "
          f"{len(variant.synergies.names)} synergy motors")
    return 0


def _check(args: argparse.Namespace) -> int:
    from graspsim.hands import load_hand

    hand = load_hand(args.hand, write_urdf=False)
    if hand.mapping:  # the glove mapping too: an unknown glove channel is named here
        from graspsim.mapping.joints import compile_mapping

        compile_mapping(hand)
    hand = load_hand(args.hand)  # a valid spec only: its URDF is written if missing or stale
    report = _inspect().check_hand(hand)
    if args.json:
        print(json_text(report))
        return 0
    coupled = (f" ({len(report['motors'])} synergy motors driving "
               f"{report['independent_joints']} coupled joints)" if report["motors"] else "")
    print(f"{report['name']}: {report['dof']} actuated DOF{coupled}, {report['joints']} joints "
          f"({report['bullet_joints']} in PyBullet), fingers {', '.join(report['fingers'])}")
    print(f"  URDF {report['urdf']}; total mass {report['spec_mass']:.3f} kg")
    for name, (lo, hi) in report["limits"].items():
        print(f"  {name:<24} [{lo:+.3f}, {hi:+.3f}] rad")
    for label, pairs in report["self_collisions"].items():
        text = ", ".join(f"{p['links'][0]}-{p['links'][1]} {p['depth_mm']} mm" for p in pairs)
        print(f"  self-collisions at {label:<22} {text or 'none'}")
    return 0


def _import(args: argparse.Namespace) -> int:
    from graspsim.handimport.refine import RefineConfig
    from graspsim.handimport.run import import_hand

    types = [t.strip() for t in (args.grasp_types or "").split(",") if t.strip()] or None
    refine = None if args.no_search else RefineConfig(
        budget=args.budget, trial_seeds=args.seeds, max_objects=args.objects)
    quiet = args.json or args.quiet
    report = import_hand(args.urdf, args.output, name=args.name,
                         **({"grasp_types": types} if types else {}),
                         collision=args.collision, force=args.force, refine=refine,
                         progress=None if quiet else (lambda line: print(f"  {line}")))
    out = {"hand_yaml": str(report.hand_yaml), "urdf": str(report.urdf),
           "fingers": list(report.fingers), "grasps": report.grasps, "shapes": report.shapes,
           "mapping_fingertip_m": {"before": round(report.mapping_before_m, 5),
                                   "after": round(report.mapping_after_m, 5)},
           "not_inferred": list(report.notes)}
    if args.json:
        print(json_text(out))
        return 0
    print(f"wrote {report.hand_yaml} and {report.urdf}: fingers {', '.join(report.fingers)}")
    for note in report.notes:
        print(f"  not inferred: {note}")
    print(f"  check it with: graspsim hands check {report.folder}")
    return 0


def _posture(hand, args: argparse.Namespace):
    """The joint vector and its label for --pose, or --grasp with --stage."""
    from graspsim.errors import UnknownNameError
    from graspsim.types import GRASP_TYPES

    if args.grasp is None:
        if args.stage is not None:
            raise SpecError(hand.name, "--stage", "goes with --grasp TYPE")
        pose = args.pose or "zero"
        return hand.posture(pose), f"pose {pose}"
    if args.pose is not None:
        raise SpecError(hand.name, "--pose", "give --pose or --grasp, not both")
    if args.grasp not in hand.grasps:
        known = [t for t in GRASP_TYPES if t in hand.grasps] or list(hand.grasps)
        raise UnknownNameError(f"grasp type of {hand.name}", args.grasp, known)
    stage = args.stage or "closed"
    g = hand.grasps[args.grasp]
    q = hand.expand(g.preshape if stage == "preshape" else g.closed)
    return q, f"{args.grasp.replace('_', ' ')}, {stage.replace('preshape', 'pre-shape')}"


def _title(hand, label: str) -> str:
    info = hand.summary()
    return f"{hand.name} | {label} | {info['dof']} DOF ({info['joints']} joints)"


@claims_outputs("output")
def _render(args: argparse.Namespace) -> int:
    from graspsim.hands import load_hand
    from graspsim.sim.render import hand_picture, panel, sheet, write_png

    if args.width < 160 or args.height < 160:
        raise SpecError(args.output, "--width/--height", "at least 160 pixels each")
    names = [n.strip() for n in (args.compare or "").split(",") if n.strip()]
    if args.compare is not None and (args.hand or len(names) < 2):
        raise SpecError(args.compare, "--compare", "name two or more hands, e.g. bh3,sah,human "
                                                   "(and no hand before it)")
    if not names:
        if not args.hand:
            raise SpecError("hands render", "hand", "name a hand (or --compare A,B,...)")
        names = [args.hand]
    hands = [load_hand(n) for n in names]
    if args.grasp == "all":
        return _render_all_grasps(hands, names, args)
    postures = [_posture(h, args) for h in hands]
    pictures = [hand_picture(h, q) for h, (q, _) in zip(hands, postures, strict=True)]
    if len(hands) == 1:
        image = panel(pictures[0], args.width, args.height, _title(hands[0], postures[0][1]))
    else:  # one scale for the sheet, so sizes compare: the largest hand fills its panel
        common = min(_fit_scale(p, args.width, args.height) for p in pictures)
        panels = [panel(p, args.width, args.height, _title(h, label), px_per_m=common)
                  for p, h, (_, label) in zip(pictures, hands, postures, strict=True)]
        posture = postures[0][1].split(", ")[0] if args.grasp else postures[0][1]
        image = sheet(panels, f"{', '.join(names)}: {posture}"
                              + (f" ({args.stage or 'closed'})" if args.grasp else "")
                              + " - same scale")
    path = write_png(args.output, image)
    print(f"wrote {path}")
    return 0


def _render_all_grasps(hands, names: list[str], args: argparse.Namespace) -> int:
    """One row per grasp type the hands share, the hands side by side at one scale."""
    import numpy as np

    from graspsim.sim.render import panel, sheet, upright_hand_picture, write_png
    from graspsim.types import GRASP_TYPES

    types = [t for t in GRASP_TYPES if all(t in h.grasps for h in hands)]
    if not types:
        raise SpecError(",".join(names), "--grasp all", "the hands share no grasp type")
    rows = []
    for gtype in types:
        args.grasp = gtype
        postures = [_posture(h, args) for h in hands]
        pictures = [upright_hand_picture(h, q) for h, (q, _) in zip(hands, postures, strict=True)]
        common = min(_fit_scale(p, args.width, args.height) for p in pictures)
        panels = [panel(p, args.width, args.height, _title(h, label), px_per_m=common)
                  for p, h, (_, label) in zip(pictures, hands, postures, strict=True)]
        rows.append(sheet(panels, f"{', '.join(names)}: {gtype.replace('_', ' ')} "
                                  f"({args.stage or 'closed'}) - same scale"))
    path = write_png(args.output, np.concatenate(rows, axis=0))
    print(f"wrote {path} ({len(types)} grasp types)")
    return 0


def _fit_scale(picture, width: int, height: int) -> float:
    """Pixels per metre at which ``picture`` just fills a panel of that size."""
    h, w = picture.rgb.shape[:2]
    return picture.px_per_m * min((width - 16) / w, (height - 64) / h)


def register(subparsers) -> None:
    """Add the `hands` command and its sub-commands."""
    p = subparsers.add_parser("hands", help="list, build, check and render hands",
                              description="Hands are data: models/<name>/hand.yaml (+ URDF).")
    sub = p.add_subparsers(dest="hands_command", metavar="SUBCOMMAND")
    p.set_defaults(func=lambda a: (p.print_help(), 2)[1])

    ls = sub.add_parser("list", help="shipped hands with DOF, joints and fingers")
    ls.add_argument("--json", action="store_true", help="print JSON only")
    ls.set_defaults(func=_list)

    b = sub.add_parser("build", help="write the URDF of a hand (deterministic)")
    b.add_argument("hand", help="hand name in models/ or path to a folder / hand.yaml")
    b.add_argument("-o", "--output", help="output folder (hand.yaml + hand.urdf)")
    b.add_argument("--hand-length", type=positive_float, help="human hand: hand length in m")
    b.add_argument("--alpha", type=finite_float, help="human hand: thumb abduction offset (deg)")
    b.add_argument("--gamma", type=finite_float, help="human hand: thumb roll offset (deg)")
    b.add_argument("--bone-lengths", help="human hand: JSON file finger -> lengths (m)")
    b.add_argument("--synergies", type=positive_int, metavar="M",
                   help="a variant driven by M motors along the hand's PMDs (needs -o)")
    b.add_argument("--basis", help="PMD basis folder (default: models/<hand>/pmd)")
    b.add_argument("--force", action="store_true", help="overwrite the variant's hand.yaml")
    b.add_argument("--bones", help="human hand: subject YAML from `graspsim glove personalise`")
    b.set_defaults(func=_build)

    c = sub.add_parser("check", help="load in PyBullet: DOF, limits, masses, self-collisions")
    c.add_argument("hand", help="hand name in models/ or a folder with hand.yaml")
    c.add_argument("--json", action="store_true", help="print JSON only")
    c.set_defaults(func=_check)

    r = sub.add_parser("render", help="render a pose or a grasp posture to a PNG (tiny renderer)",
                       description="A picture centred and framed on the hand, with a title "
                                   "(hand, posture, DOF) and a scale bar.")
    r.add_argument("hand", nargs="?", help="hand name in models/ or a path")
    r.add_argument("--pose", default=None,
                   help="zero (default), open, closed or another named pose")
    r.add_argument("--grasp", help="a grasp type: render its pre-shape or closed posture "
                                   "(all: one row per grasp type)")
    r.add_argument("--stage", choices=("preshape", "closed"),
                   help="with --grasp: which posture (default closed)")
    r.add_argument("--compare", metavar="A,B,...",
                   help="several hands side by side on one sheet, at one scale")
    r.add_argument("-o", "--output", default="hand.png", help="PNG to write (default hand.png)")
    add_force_arg(r, "an existing PNG")
    r.add_argument("--width", type=positive_int, default=640, help="image width in pixels")
    r.add_argument("--height", type=positive_int, default=480, help="image height in pixels")
    r.set_defaults(func=_render)

    i = sub.add_parser(
        "import", help="a hand.yaml inferred from a URDF (fingers, palm, approach, postures)",
        description="Reads the URDF's kinematic tree (mimic joints included) and infers the "
                    "fingers, tips, joint roles, palm frame and approach axis, each grasp "
                    "type's postures (the planner in joint space on the shipped objects of "
                    "that type) and a glove mapping (fingertip agreement with the human hand). "
                    "Writes OUTPUT/hand.yaml (every inferred field commented), hand.urdf and "
                    "meshes/.")
    i.add_argument("urdf", help="the hand's URDF file")
    i.add_argument("-o", "--output", required=True, help="the new hand's folder")
    i.add_argument("--name", help="hand name (default: the folder's name)")
    i.add_argument("--grasp-types", metavar="A,B", help="grasp types to infer (default all)")
    i.add_argument("--collision", choices=("primitives", "mesh"), default="mesh",
                   help="keep collision meshes (default) or replace them by fitted primitives")
    i.add_argument("--no-search", action="store_true",
                   help="keep the first-guess postures from the joint roles (no planner)")
    i.add_argument("--budget", type=positive_int, default=96,
                   help="stage-1 candidates per posture search (default 96)")
    i.add_argument("--seeds", type=positive_int, default=2,
                   help="seeds per object when choosing a grasp type's posture (default 2)")
    i.add_argument("--objects", type=positive_int, default=4,
                   help="reference objects per grasp type at most (default 4)")
    add_force_arg(i, "an existing hand.yaml in the folder")
    i.add_argument("--json", action="store_true", help="print JSON only")
    i.add_argument("--quiet", action="store_true", help="no progress lines")
    i.set_defaults(func=_import)
