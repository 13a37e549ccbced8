"""``graspsim pmd report``: PNG figures and a markdown page of a PMD basis, next to seed 000."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from graspsim.errors import SpecError
from graspsim.pmd.analysis import (
    SEED,
    closed_posture_errors,
    finger_capture,
    finger_lines,
    heldout_postures,
    joint_segments,
    line_angles,
    pmd_loadings,
    reconstruction_errors,
    zero_point,
)
from graspsim.pmd.basis import PmdBasis

FIGURES = ("fig3_histograms.png", "fig4_variance.png", "fig5_pmd3.png", "fig6_lines.png",
           "fig7_joints.png", "fig9_box.png", "reconstruction.png")
FINGER_COLOURS = {"thumb": "red", "index": "green", "middle": "black", "ring": "gold"}
MAX_SCATTER = 4000


def default_heldout() -> list[Path]:
    """The shipped grasp recordings (recordings/synthetic/*/<type>_NN.csv)."""
    from graspsim.assets import data_dir

    root = data_dir("recordings") / "synthetic"
    return sorted(p for p in root.glob("*/*_[0-9][0-9].csv"))


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _subsample(n: int, k: int = MAX_SCATTER) -> np.ndarray:
    return np.arange(n) if n <= k else np.linspace(0, n - 1, k).astype(int)


def _fig_histograms(basis: PmdBasis, path: Path) -> None:
    plt = _plt()
    j = basis.dim
    cols = 4
    rows = int(np.ceil(j / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.3 * rows), squeeze=False)
    for k, name in enumerate(basis.joint_names):
        ax = axes[k // cols][k % cols]
        edges = np.rad2deg(basis.hist_edges[k])
        ax.stairs(basis.hist_counts[k], edges, fill=True, color="tab:blue")
        for lim in (basis.lower[k], basis.upper[k]):
            ax.axvline(np.rad2deg(lim), color="red", lw=1)
        ax.set_title(f"{name} ({basis.out_of_limits.get(name, 0)} out)", fontsize=8)
        ax.tick_params(labelsize=7)
    for k in range(j, rows * cols):
        axes[k // cols][k % cols].axis("off")
    fig.suptitle(f"{basis.hand}: mapped samples per joint (deg); red = joint limits (Fig. 3)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _fig_variance(basis: PmdBasis, path: Path) -> None:
    plt = _plt()
    ex = 100 * basis.explained()
    k = np.arange(1, basis.dim + 1)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.bar(k, ex, color="tab:blue", label="variance of each PMD")
    ax.plot(k, np.cumsum(ex), "o-", color="tab:red", label="cumulative")
    ax.axhline(100 * SEED["explained_3"], color="gray", ls=":", lw=1,
               label=f"seed: 3 PMDs {100 * SEED['explained_3']:.2f} %")
    ax.set_xlabel("PMD")
    ax.set_ylabel("% of total variance")
    ax.set_xticks(k)
    ax.set_ylim(0, 102)
    ax.legend(fontsize=8, loc="center right")
    ax.set_title(f"{basis.hand}: variance per PMD (Fig. 4)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _scatter3(ax, q, colours, size=2, alpha=0.5, **kw):
    ax.scatter(q[:, 0], q[:, 1], q[:, 2], c=colours, s=size, alpha=alpha, linewidths=0, **kw)
    ax.set_xlabel("PMD 1")
    ax.set_ylabel("PMD 2")
    ax.set_zlabel("PMD 3")


def _fig_pmd3(basis: PmdBasis, q: np.ndarray, groups: np.ndarray, path: Path) -> None:
    plt = _plt()
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    cmap = plt.get_cmap("tab20")
    idx = _subsample(len(q))
    for gid in range(1, 18):
        sel = idx[groups[idx] == gid]
        if len(sel):
            _scatter3(ax, q[sel], [cmap((gid - 1) % 20)], size=4, alpha=0.6, label=str(gid))
    ax.legend(fontsize=6, ncol=2, markerscale=4, title="group", title_fontsize=7,
              loc="upper left")
    ax.set_title(f"{basis.hand}: samples in the 3-PMD space by Table I group (Fig. 5)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _fig_lines(basis, q, groups, lines, path: Path) -> None:
    plt = _plt()
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    for finger, line in lines.items():
        sel = groups == line.group
        colour = FINGER_COLOURS.get(finger, "blue")
        _scatter3(ax, q[sel], [colour], size=4, alpha=0.4)
        ends = np.array([line.centre - 0.6 * line.length * line.direction,
                         line.centre + 0.6 * line.length * line.direction])
        ax.plot(ends[:, 0], ends[:, 1], ends[:, 2], color=colour, lw=2.5, label=finger)
    ax.legend(fontsize=8)
    ax.set_title(f"{basis.hand}: single-finger groups and their lines (Fig. 6)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _fig_joints(basis, segments, path: Path) -> None:
    plt = _plt()
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    cmap = plt.get_cmap("tab20")
    for k, (name, (a, b)) in enumerate(segments.items()):
        if np.linalg.norm(b - a) < 1e-9:
            continue
        ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=cmap(k % 20), lw=2,
                label=f"{k + 1} {name}")
        ax.text(*b, str(k + 1), fontsize=7)
    ax.set_xlabel("PMD 1")
    ax.set_ylabel("PMD 2")
    ax.set_zlabel("PMD 3")
    ax.legend(fontsize=6, loc="upper left")
    ax.set_title(f"{basis.hand}: each joint's range in the 3-PMD space (Fig. 7)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _box_edges(lo, hi):
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
    for i in range(8):
        for j in range(i + 1, 8):
            if np.sum(corners[i] != corners[j]) == 1:
                yield corners[[i, j]]


def _fig_box(basis, q, inside, path: Path) -> None:
    plt = _plt()
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    idx = _subsample(len(q))
    colours = np.where(inside[idx], "tab:blue", "tab:orange")
    _scatter3(ax, q[idx], colours, size=2, alpha=0.4)
    lo, hi = basis.box(3)
    for edge in _box_edges(lo, hi):
        ax.plot(edge[:, 0], edge[:, 1], edge[:, 2], color="k", lw=1)
    ax.set_title(f"{basis.hand}: workspace box, mean ± {basis.box_k[2]:.2f}·σ per PMD, holds "
                 f"{100 * inside.mean():.1f} % (Fig. 9)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _fig_reconstruction(basis, errs_all, errs_hold, n_files, path: Path) -> None:
    plt = _plt()
    k = np.arange(1, basis.dim + 1)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(k, np.rad2deg(errs_all), "o-", label="all frames")
    if errs_hold is not None:
        ax.plot(k, np.rad2deg(errs_hold), "s--", label="hold phase")
    ax.set_xlabel("m (PMDs kept)")
    ax.set_ylabel("RMS joint error (deg)")
    ax.set_xticks(k)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{basis.hand}: held-out postures projected into the m-PMD space "
                 f"({n_files} recordings)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _vec(v, digits=4) -> str:
    return "(" + ", ".join(f"{x:.{digits}f}" for x in v) + ")"


def report_data(basis: PmdBasis, heldout: list[Path] | None = None) -> dict:
    """Every figure the report shows, as numbers (the markdown and the tests read these)."""
    from graspsim.hands import load_hand
    from graspsim.mapping.joints import compile_mapping

    mapping = compile_mapping(load_hand(basis.hand))
    if tuple(mapping.target_names) != tuple(basis.joint_names):
        raise SpecError(basis.hand, "joint_names", "the basis does not match the hand's "
                        "independent joints")
    h = basis.samples.astype(float)
    q = basis.project(h, 3)
    lo, hi = basis.box(3)
    inside = np.all((q >= lo - 1e-6) & (q <= hi + 1e-6), axis=1)
    lines = finger_lines(basis)
    data = {"basis": basis, "mapping": mapping, "q3": q, "inside": inside, "lines": lines,
            "angles": line_angles(lines), "segments": joint_segments(basis),
            "zero": zero_point(basis, mapping), "capture": finger_capture(basis),
            "loadings": [pmd_loadings(basis, k) for k in range(1, min(5, basis.dim) + 1)],
            "closed": closed_posture_errors(basis, mapping),
            "closed_box": closed_posture_errors(basis, mapping, box=True)}
    files = default_heldout() if heldout is None else [Path(p) for p in heldout]
    data["heldout_files"] = files
    if files:
        post, hold = heldout_postures(files, mapping)
        data["recon_all"] = reconstruction_errors(basis, post)
        data["recon_hold"] = reconstruction_errors(basis, post[hold]) if hold.any() else None
        q_held = basis.project(post, 3)
        data["heldout_inside"] = float(np.mean(np.all((q_held >= lo) & (q_held <= hi), axis=1)))
    return data


def _markdown(d: dict, timings: dict) -> str:
    b: PmdBasis = d["basis"]
    ex = b.explained()
    lines, angles = d["lines"], d["angles"]
    thumb = [v for (a, c), v in angles.items() if "thumb" in (a, c)]
    im = angles.get(("index", "middle"))
    within = 1 - sum(b.out_of_limits.values()) / max(1, b.samples_read * b.dim)
    rule = "clipped" if b.sample_count == b.samples_read else "dropped"
    out = [f"# PMD report: {b.hand}", "",
           f"Basis fitted on {b.sample_count} of {b.samples_read} mapped glove samples (out-of-"
           f"limit joints {rule}), origin = per-joint {b.origin_kind}; protocol "
           f"{b.protocol}; {len(b.sources)} recordings, sha256 {b.source_hash[:16]}…", ""]
    out += ["## Seed 000 vs ours", "", "| figure | seed 000 | ours |", "| --- | --- | --- |",
            f"| variance in 3 PMDs | {100 * SEED['explained_3']:.2f} % | "
            f"{100 * ex[:3].sum():.2f} % |"]
    if thumb:
        out.append(f"| thumb line vs the others | 88.9–89.4° | {min(thumb):.1f}–"
                   f"{max(thumb):.1f}° |")
    if im is not None:
        out.append(f"| index–middle lines | 5.8° | {im:.1f}° |")
    out += [f"| \"0\" configuration in 3-PMD | {_vec(SEED['zero_point'])} | {_vec(d['zero'])} |",
            f"| joint values within the limits | \"most\" | {100 * within:.1f} % |",
            f"| 90 % box (3-PMD) | multiples of σ | mean ± {b.box_k[2]:.2f}·σ |", ""]
    out += ["Where and why ours differ: see *Differences* at the end.", ""]
    out += ["## Variance per PMD (Fig. 4)", "", "![variance](fig4_variance.png)", "",
            "| PMD | " + " | ".join(str(k + 1) for k in range(b.dim)) + " |",
            "| --- |" + " --- |" * b.dim,
            "| % | " + " | ".join(f"{100 * x:.2f}" for x in ex) + " |",
            "| cumulative % | " + " | ".join(f"{100 * x:.2f}" for x in np.cumsum(ex)) + " |", "",
            "| PMD | what it moves (weights ≥ 0.2) |", "| --- | --- |"]
    out += [f"| {k + 1} | {text} |" for k, text in enumerate(d["loadings"])]
    out += ["", "Share of each finger's flexion direction inside the 3-PMD space: "
            + ", ".join(f"{f} {100 * v:.0f} %" for f, v in d["capture"].items()) + ".", ""]
    out += ["## Mapped samples per joint (Fig. 3) and the origin", "",
            "![histograms](fig3_histograms.png)", "",
            "| joint | out of limits | origin (rad) | seed h̄ (rad) |", "| --- | --- | --- | --- |"]
    seed_origin = SEED["origin"] if b.dim == len(SEED["origin"]) else [None] * b.dim
    for k, name in enumerate(b.joint_names):
        so = "" if seed_origin[k] is None else f"{seed_origin[k]:.2f}"
        out.append(f"| {name} | {b.out_of_limits.get(name, 0)} | {b.origin[k]:.3f} | {so} |")
    out += ["", "## The 3-PMD space (Fig. 5)", "", "![3-PMD space](fig5_pmd3.png)", ""]
    out += ["## Single-finger lines (Fig. 6, Tables III–IV)", "", "![lines](fig6_lines.png)", "",
            "| finger (group) | direction (unit) | length | share of the group's 3-PMD variance"
            " | seed vector |", "| --- | --- | --- | --- | --- |"]
    for f, ln in lines.items():
        seed_v = SEED["lines"].get(f)
        out.append(f"| {f} ({ln.group}) | {_vec(ln.direction)} | {ln.length:.3f} | "
                   f"{100 * ln.straightness:.1f} % | {_vec(seed_v) if seed_v else ''} |")
    out += ["", "| angle between | seed (deg) | ours (deg) |", "| --- | --- | --- |"]
    for (a, c), v in angles.items():
        seed_a = SEED["angles"].get((a, c))
        out.append(f"| {a} – {c} | {seed_a:.2f} | {v:.2f} |" if seed_a is not None else
                   f"| {a} – {c} | | {v:.2f} |")
    out += ["", "## Joint contributions (Fig. 7)", "", "![joints](fig7_joints.png)", "",
            "| joint | segment length in 3-PMD (rad) | direction |", "| --- | --- | --- |"]
    for name, (p0, p1) in d["segments"].items():
        seg = p1 - p0
        n = float(np.linalg.norm(seg))
        out.append(f"| {name} | {n:.3f} | {_vec(seg / n, 3) if n > 1e-9 else '—'} |")
    lo, hi = b.box(3)
    out += ["", "## Workspace box (Fig. 9)", "", "![box](fig9_box.png)", "",
            f"Box = score mean ± k·σ per PMD with k = {b.box_k[2]:.3f} (the smallest multiple "
            f"holding {100 * b.coverage:.0f} % of "
            + ("each Table I group's samples" if b.extra.get("box_rule") == "groups" else
               "the fitted samples") + " in 3 PMDs; it holds "
            f"{100 * d['inside'].mean():.1f} %): low {_vec(lo)}, high {_vec(hi)}. "
            f"σ = {_vec(b.score_std[:3])}.", ""]
    if "recon_all" in d:
        ra, rh = d["recon_all"], d.get("recon_hold")
        out += ["## Reconstruction of held-out postures", "", "![reconstruction]"
                "(reconstruction.png)", "",
                f"{len(d['heldout_files'])} held-out grasp recordings mapped through the direct "
                "mapping (clipped to limits), projected into the m-PMD space and back; RMS over "
                f"joints and frames. {100 * d['heldout_inside']:.1f} % of their frames lie in "
                "the 90 % box.", "",
                "| m | " + " | ".join(str(k + 1) for k in range(b.dim)) + " |",
                "| --- |" + " --- |" * b.dim,
                "| all frames (deg) | " + " | ".join(f"{np.rad2deg(x):.2f}" for x in ra) + " |"]
        if rh is not None:
            out.append("| hold phase (deg) | " + " | ".join(f"{np.rad2deg(x):.2f}" for x in rh)
                       + " |")
        out.append("")
    out += ["## Closed grasp postures in the 3-PMD space", "",
            "| grasp type | RMS error (deg) | max joint error (deg) | with the 90 % box: RMS |",
            "| --- | --- | --- | --- |"]
    for gtype, (h, h3) in d["closed"].items():
        hb = d["closed_box"][gtype][1]
        err = np.rad2deg(h3 - h)
        out.append(f"| {gtype} | {np.sqrt(np.mean(err**2)):.1f} | {np.abs(err).max():.1f} | "
                   f"{np.rad2deg(np.sqrt(np.mean((hb - h) ** 2))):.1f} |")
    out += ["", "## Differences from seed 000", "", _differences(d), "",
            "## Timing", "", ", ".join(f"{k} {v:.2f} s" for k, v in timings.items()), ""]
    return "\n".join(out)


def _differences(d: dict) -> str:
    b: PmdBasis = d["basis"]
    ex = 100 * b.explained()
    lines, cap = d["lines"], d["capture"]
    shares = ", ".join(f"{f} {100 * ln.straightness:.0f} %" for f, ln in lines.items())
    captured = ", ".join(f"{f} {100 * v:.0f} %" for f, v in cap.items())
    dropped = b.samples_read - b.sample_count
    worst = max(b.out_of_limits, key=b.out_of_limits.get) if b.out_of_limits else None
    text = [
        f"- **Variance** ({ex[:3].sum():.1f} % vs 70.54 %): close in number; the structure "
        "is in the PMD table above. Ours comes from synthetic subjects (recordings/README.md), "
        "the seed's from real people; the seed notes the figure depends on the selection of "
        "samples (84.71 % in its reference [10]).",
        f"- **Finger lines**: each single-finger group is a line here too (share of the "
        f"group's 3-PMD variance along its line: {shares}). How much of each finger's flexion "
        f"direction the 3-PMD space holds: {captured}. Two fingers whose flexion lies wholly in "
        "the space keep, as lines, the angle their directions have in joint space: 90°, since "
        "their joints are disjoint; the seed's index–middle 5.8° says its 3-PMD space held only "
        "the *sum* of index and middle flexion. The synthetic subjects model that coupling "
        "(graspsim/pmd/synthetic.py: index and middle share κ = 0.7–0.9 of their curl and a "
        "moved one drags its still partner by κ) and move the thumb's roll, abduction and "
        "flexion along one opposition level (τ = 0.6–0.8), so one PMD is the thumb's own, as "
        "the seed's thumb line at ~89° from every finger says.",
        "- **Origin**: the seed's h̄ holds negative flexions (thumb roll −0.7 rad) outside the "
        "SAH's limits as graspsim models them (facts.md §2): its glove calibration and joint "
        "zeroes differ from ours. Ours is the per-joint mode of the samples, i.e. where the "
        "still joints rest.",
        f"- **Limits**: {100 * (1 - dropped / b.samples_read):.0f} % of our samples are fitted"
        + (" (the rest fell outside a joint limit and were dropped"
           + (f"; {worst} was out in {b.out_of_limits[worst]} of them)." if worst else ").")
           if dropped else
           "; a joint past its limit (the synthetic subjects sweep human ranges, up to 115° "
           "PIP and 80° thumb abduction, wider than the SAH's) is clipped onto it, as the "
           "hand is driven, so a thumb in full opposition stays in the data"
           + (f" ({worst}: {b.out_of_limits[worst]} samples clipped)." if worst else ".")),
    ]
    return "\n".join(text)


def write_report(basis: PmdBasis, out_dir: str | Path, heldout: list | None = None,
                 force: bool = False, max_heldout: int | None = None) -> dict:
    """Write the figures and ``report.md`` into ``out_dir`` (refuses to overwrite)."""
    out_dir = Path(out_dir)
    md = out_dir / "report.md"
    if not force and (md.exists() or any((out_dir / f).exists() for f in FIGURES)):
        raise SpecError(out_dir, None, "holds a PMD report already; use --force to overwrite")
    if basis.samples is None or basis.hist_counts is None:
        raise SpecError(basis.hand, "samples", "the basis stores no samples or histograms")
    t0 = time.perf_counter()
    files = default_heldout() if heldout is None else list(heldout)
    if max_heldout is not None:
        files = files[:: max(1, len(files) // max_heldout)][:max_heldout]
    d = report_data(basis, files)
    t1 = time.perf_counter()
    out_dir.mkdir(parents=True, exist_ok=True)
    groups = basis.sample_groups
    _fig_histograms(basis, out_dir / FIGURES[0])
    _fig_variance(basis, out_dir / FIGURES[1])
    _fig_pmd3(basis, d["q3"], groups, out_dir / FIGURES[2])
    _fig_lines(basis, d["q3"], groups, d["lines"], out_dir / FIGURES[3])
    _fig_joints(basis, d["segments"], out_dir / FIGURES[4])
    _fig_box(basis, d["q3"], d["inside"], out_dir / FIGURES[5])
    figures = [str(out_dir / f) for f in FIGURES[:6]]
    if "recon_all" in d:
        _fig_reconstruction(basis, d["recon_all"], d.get("recon_hold"), len(files),
                            out_dir / FIGURES[6])
        figures.append(str(out_dir / FIGURES[6]))
    t2 = time.perf_counter()
    md.write_text(_markdown(d, {"analysis": t1 - t0, "figures": t2 - t1}))
    ex = basis.explained()
    summary = {"markdown": str(md), "figures": figures,
               "explained_3": round(float(ex[:3].sum()), 4),
               "angles": {f"{a}-{c}": round(v, 2) for (a, c), v in d["angles"].items()},
               "zero_point": [round(float(x), 4) for x in d["zero"]],
               "box_k3": round(float(basis.box_k[2]), 4),
               "heldout_files": len(files), "seconds": round(time.perf_counter() - t0, 2)}
    if "recon_all" in d:
        summary["reconstruction_rms_deg"] = [round(float(np.rad2deg(x)), 3)
                                             for x in d["recon_all"]]
    return summary
