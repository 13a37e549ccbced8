"""``graspsim design report``: a study folder's history, Pareto front, importances, best designs.

Writes ``report.md`` and ``report.json`` with the figures ``history.png`` (score per design
in order, the best so far, the base), ``pareto.png`` (training success vs actuated DOF, the
non-dominated designs joined), ``importances.png`` (fANOVA importances of the parameters,
seeded), ``types.png`` (success per grasp type of the base and the best, Wilson 95 %
intervals, training and held-out) and ``render.png`` (base and best side by side at one
scale, at the constraint pose), and copies the best designs' hand folders into ``best/``.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from graspsim.design import folder as files
from graspsim.design.run import ranked
from graspsim.errors import GraspSimError
from graspsim.experiments.report import Rate
from graspsim.types import GRASP_TYPES


def load_study_folder(root: str | Path) -> dict:
    """Manifest, history rows (from the study database), base and held-out scores."""
    from graspsim.design.study import finished, optuna_module

    root = Path(root)
    manifest = files.read_json(root / files.MANIFEST)
    if manifest is None:
        raise GraspSimError(f"{root}: no {files.MANIFEST}; not a folder of graspsim design run")
    optuna = optuna_module()
    try:
        study = optuna.load_study(study_name=manifest["study_name"],
                                  storage=files.storage_url(root))
    except KeyError:
        raise GraspSimError(f"{root / files.STUDY_DB}: holds no study "
                            f"{manifest['study_name']!r}") from None
    rows = []
    for t in finished(study):
        if "outcome" in t.user_attrs:
            rows.append({**t.user_attrs["outcome"], "number": t.number, "state": t.state.name})
    return {"root": root, "manifest": manifest, "rows": rows, "study": study,
            "base": files.read_json(root / files.BASE),
            "heldout": files.read_json(root / files.HELDOUT, {}) or {}}


def pareto_front(points: list[tuple[str, float, float]]) -> list[str]:
    """Names of the points (name, success, dof) no other point beats on both (more success,
    fewer DOF), in order of DOF."""
    front = []
    for name, s, d in points:
        beaten = any((s2 >= s and d2 <= d) and (s2 > s or d2 < d) for _, s2, d2 in points)
        if not beaten:
            front.append((d, -s, name))
    return [name for _, _, name in sorted(front)]


def importances(study, seed: int = 0) -> dict[str, float]:
    """fANOVA importances over the designs that ran to the end ({} with fewer than 3)."""
    from graspsim.design.study import optuna_module

    optuna = optuna_module()
    full = [t for t in study.get_trials(deepcopy=False,
                                        states=(optuna.trial.TrialState.COMPLETE,))
            if not t.user_attrs.get("outcome", {}).get("rejected")]
    if len(full) < 3 or len({t.value for t in full}) < 2:
        return {}
    scratch = optuna.create_study(direction="maximize")
    scratch.add_trials(full)
    evaluator = optuna.importance.FanovaImportanceEvaluator(seed=seed)
    return dict(optuna.importance.get_param_importances(scratch, evaluator=evaluator))


def _rates(tally: dict | None) -> dict[str, Rate]:
    if not tally:
        return {}
    return {t: Rate(int(s), int(n)) for t, (s, n) in tally.get("by_type", {}).items()}


def _total(tally: dict | None) -> Rate:
    if not tally:
        return Rate(0, 0)
    return Rate(int(tally["successes"]), int(tally["trials"]))


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_history(rows: list[dict], base: dict | None, path: Path) -> Path:
    """Score per design in order; the best so far; the base's score."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    kinds = (("ran", lambda r: not r["rejected"] and not r["pruned"], "o", "tab:blue"),
             ("pruned", lambda r: r["pruned"], "v", "tab:orange"),
             ("rejected", lambda r: bool(r["rejected"]), "x", "tab:red"))
    for label, keep, marker, color in kinds:
        pts = [(k, r["score"] if not r["pruned"] else r["success"])
               for k, r in enumerate(rows) if keep(r)]
        if pts:
            ax.scatter(*zip(*pts, strict=True), marker=marker, color=color, label=label)
    best, curve = float("-inf"), []
    for r in rows:
        if not r["rejected"] and not r["pruned"]:
            best = max(best, r["score"])
        curve.append(best if best > float("-inf") else float("nan"))
    ax.plot(range(len(rows)), curve, color="tab:green", label="best so far")
    if base is not None:
        ax.axhline(base["score"], color="grey", linestyle="--", label="base hand")
    ax.set_xlabel("design (in the order the optimiser proposed them)")
    ax.set_ylabel("score: training success rate minus penalties")
    ax.set_title("design history")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_pareto(points: list[tuple[str, float, float]], front: list[str], path: Path) -> Path:
    """Training success vs actuated DOF, the Pareto front joined; designs at one spot share
    one marker, labelled with their count."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    spots: dict[tuple[float, float], list[str]] = {}
    for name, s, d in points:
        spots.setdefault((d, round(100 * s, 6)), []).append(name)
    for (d, s), names in spots.items():
        base = "base" in names
        ax.scatter(d, s, color="black" if base else "tab:blue", marker="s" if base else "o",
                   s=30 + 12 * len(names), zorder=3)
        shown = [n for n in names if n == "base" or n in front]
        if shown:
            more = len(names) - len(shown)
            label = ", ".join(shown[:3]) + (f" (+{more})" if more > 0 else "")
            ax.annotate(label, (d, s), textcoords="offset points", xytext=(6, 4), fontsize=8)
    by_name = {n: (d, 100 * s) for n, s, d in points}
    if front:
        xs, ys = zip(*(by_name[n] for n in front), strict=True)
        ax.step(xs, ys, where="post", color="tab:green", label="Pareto front")
        ax.legend(loc="lower right")
    dofs = sorted({d for _, _, d in points})
    ax.set_xticks(dofs)
    ax.set_xlim(min(dofs) - 1, max(dofs) + 1)
    ax.set_xlabel("actuated DOF (synergy motors, or independent joints)")
    ax.set_ylabel("training success (%)")
    ax.set_ylim(-5, 105)
    ax.set_title("success vs actuation")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_importances(values: dict[str, float], path: Path) -> Path:
    """Horizontal bars of parameter importances."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 0.5 * max(2, len(values)) + 1.5))
    names = list(values)[::-1]
    ax.barh(names, [values[n] for n in names], color="tab:purple")
    ax.set_xlabel("importance (fANOVA, share of the score's variance)")
    ax.set_title("parameter importances")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_types(groups: dict[str, dict[str, Rate]], path: Path) -> Path:
    """Success per grasp type for each (hand, object set), with Wilson 95 % intervals."""
    import numpy as np

    plt = _plt()
    types = [t for t in GRASP_TYPES if any(t in g for g in groups.values())]
    width = 0.8 / max(1, len(groups))
    fig, ax = plt.subplots(figsize=(max(7.0, 1.6 * len(types) + 3), 4.4))
    for k, (label, rates) in enumerate(groups.items()):
        vals, lo, hi = [], [], []
        for t in types:
            r = rates.get(t)
            v = r.value if r is not None and r.n else np.nan
            a, b = r.interval if r is not None and r.n else (np.nan, np.nan)
            vals.append(100 * v)
            lo.append(100 * (v - a))
            hi.append(100 * (b - v))
        x = np.arange(len(types)) + (k - (len(groups) - 1) / 2) * width
        ax.bar(x, vals, width, yerr=[lo, hi], capsize=3, label=label)
    ax.set_xticks(range(len(types)), types)
    ax.set_ylim(0, 105)
    ax.set_ylabel("success (%), bars: Wilson 95 % interval")
    ax.set_title("success per grasp type: base vs best")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def render_pair(base_folder: str | Path, best_folder: str | Path, path: Path,
                pose: str = "open", width: int = 480, height: int = 400) -> Path:
    """The base and the best hand at a pose (zero if either lacks it), side by side at one
    scale."""
    from graspsim.hands import load_hand
    from graspsim.sim.render import hand_picture, panel, sheet, write_png

    hands = [load_hand(base_folder), load_hand(best_folder)]
    pose = pose if all(pose in h.poses for h in hands) else "zero"
    pictures = [hand_picture(h, h.posture(pose), size=512) for h in hands]
    common = min(p.px_per_m * min((width - 16) / p.rgb.shape[1], (height - 64) / p.rgb.shape[0])
                 for p in pictures)
    panels = [panel(p, width, height, f"{label}: {h.name}, {h.summary()['dof']} DOF",
                    px_per_m=common)
              for p, h, label in zip(pictures, hands, ("base", "best"), strict=True)]
    return write_png(path, sheet(panels, f"base vs best design, pose {pose} - same scale"))


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header),
            *("| " + " | ".join(r) + " |" for r in rows), ""]


def write_design_report(root: str | Path, out: str | Path, top: int = 3) -> dict:
    """Write the report of the study in ``root`` into ``out``; returns report.json's data."""
    data = load_study_folder(root)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows, base, heldout, manifest = data["rows"], data["base"], data["heldout"], data["manifest"]
    if not rows:
        raise GraspSimError(f"{data['root']}: no finished design yet")
    best = ranked(rows)
    points = [(r["design"], r["success"], r["dof"]) for r in best]
    if base is not None:
        points.append(("base", base["success"], base["dof"]))
    front = pareto_front(points)
    imp = importances(data["study"], manifest["spec"].get("seed", 0))
    figures = [plot_history(rows, base, out / "history.png").name,
               plot_pareto(points, front, out / "pareto.png").name]
    if imp:
        figures.append(plot_importances(imp, out / "importances.png").name)
    chosen = best[:top]
    groups = {}
    if base is not None:
        groups["base, training"] = _rates(base["tally"])
    if chosen:
        groups[f"{chosen[0]['design']}, training"] = _rates(chosen[0]["tally"])
    if "base" in heldout:
        groups["base, held-out"] = _rates(heldout["base"])
    if chosen and chosen[0]["design"] in heldout:
        groups[f"{chosen[0]['design']}, held-out"] = _rates(heldout[chosen[0]["design"]])
    if groups:
        figures.append(plot_types(groups, out / "types.png").name)
    best_dir = out / "best"
    for r in chosen:
        src = data["root"] / "hands" / r["design"]
        dst = best_dir / r["design"]
        if dst.exists():
            shutil.rmtree(dst)
        dst.mkdir(parents=True)
        for name in ("hand.yaml", "hand.urdf"):
            shutil.copyfile(src / name, dst / name)
    if chosen:
        from graspsim.hands import load_hand

        base_folder = load_hand(manifest["spec"]["base"], write_urdf=False).source.parent
        figures.append(render_pair(base_folder, best_dir / chosen[0]["design"],
                                   out / "render.png",
                                   manifest["spec"].get("pose") or "zero").name)
    summary = {"study": manifest["name"], "spec_file": manifest["spec_file"],
               "designs": len(rows), "pruned": sum(r["pruned"] for r in rows),
               "rejected": sum(bool(r["rejected"]) for r in rows),
               "base": None if base is None else {"success": base["success"],
                                                  "score": base["score"], "dof": base["dof"]},
               "best": [{k: r[k] for k in ("design", "values", "success", "score", "dof",
                                           "motors", "mass")} for r in chosen],
               "pareto_front": front, "importances": imp,
               "heldout": {k: _total(v).to_dict() for k, v in heldout.items()},
               "figures": figures}
    files.write_json(out / "report.json", summary)
    (out / "report.md").write_text(_markdown(summary, rows, base, heldout, groups))
    return summary


def _markdown(summary: dict, rows: list[dict], base: dict | None, heldout: dict,
              groups: dict[str, dict[str, Rate]]) -> str:
    lines = [f"# Design study {summary['study']}", "",
             f"Spec: `{summary['spec_file']}`; {summary['designs']} designs "
             f"({summary['pruned']} pruned after their first objects, {summary['rejected']} "
             "rejected by their constraints).", ""]
    head = ["", "training", "held-out"]
    table = []
    for name in ["base", *(b["design"] for b in summary["best"])]:
        train = (_total(base["tally"]) if name == "base" and base is not None else
                 _total(next((r["tally"] for r in rows if r["design"] == name), None)))
        table.append([name, train.cell(), _total(heldout.get(name)).cell()])
    lines += ["## Base vs best (success, Wilson 95 % interval)", "", *_table(head, table)]
    if summary["best"]:
        b = summary["best"][0]
        lines += [f"Best design `{b['design']}`: " + ", ".join(
            f"{k} = {v:.4g}" for k, v in sorted(b["values"].items())) + "; "
            f"{b['dof']} actuated DOF, {b['mass']:.3f} kg. Its hand folder is `best/"
            f"{b['design']}/`.", ""]
    if groups:
        types = [t for t in GRASP_TYPES if any(t in g for g in groups.values())]
        lines += ["## Success per grasp type", "",
                  *_table(["", *types], [[label, *(g.get(t, Rate(0, 0)).cell() for t in types)]
                                         for label, g in groups.items()])]
    lines += ["## History", "", *_table(
        ["design", "score", "success", "DOF", "mass (kg)", "state"],
        [[r["design"], f"{r['score']:.3f}", f"{100 * r['success']:.0f} % of "
          f"{r['tally']['trials']}", str(r["dof"]), f"{r['mass']:.3f}",
          ("rejected: " + r["rejected"]) if r["rejected"] else
          ("pruned" if r["pruned"] else "ran")] for r in rows])]
    lines += [f"Pareto front (success vs DOF): {', '.join(summary['pareto_front'])}", ""]
    if summary["importances"]:
        lines += ["Parameter importances (fANOVA): " + ", ".join(
            f"{k} {v:.2f}" for k, v in summary["importances"].items()), ""]
    lines += [f"![{f}]({f})" for f in summary["figures"]]
    return "\n".join(lines) + "\n"
