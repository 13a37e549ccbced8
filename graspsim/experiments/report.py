"""The experiment report: success per hand and grasp type with Wilson intervals, plots, ranking.

``write_report(RESULTS, DIR)`` reads a results folder and writes ``DIR/report.md`` and
``DIR/report.html`` (the same sections), with PNG plots: a hand x grasp type heatmap, grouped
bars, the epsilon distribution and one curve per swept parameter. Rates count trials that ran
(``status == ok``); ``not_supported`` combinations and ``failed`` rows (errors) are listed
apart and never count as grasp failures.
"""

from __future__ import annotations

import html
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from graspsim.errors import GraspSimError
from graspsim.experiments.spec import TrialKey
from graspsim.experiments.store import PLANS_DIR, FolderLock, read_manifest, read_results
from graspsim.sim.engine import DEFAULT_ENGINE
from graspsim.types import GRASP_TYPES

Z95 = 1.959963984540054


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % by default); (nan, nan) at n=0."""
    if n <= 0:
        return (math.nan, math.nan)
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # the interval holds p (rounding can put centre - half a hair above 0 at p = 0)
    return (min(p, max(0.0, centre - half)), max(p, min(1.0, centre + half)))


@dataclass(frozen=True)
class Rate:
    """Successes out of n trials, with the Wilson 95 % interval."""

    successes: int
    n: int

    @property
    def value(self) -> float:
        """The success rate (nan when nothing ran)."""
        return self.successes / self.n if self.n else math.nan

    @property
    def interval(self) -> tuple[float, float]:
        """Wilson 95 % interval."""
        return wilson_interval(self.successes, self.n)

    def cell(self) -> str:
        """``80 % [49, 94] n=10`` (percent)."""
        if not self.n:
            return "–"
        lo, hi = self.interval
        return f"{100 * self.value:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}] n={self.n}"

    def to_dict(self) -> dict:
        """Plain JSON."""
        lo, hi = self.interval
        return {"successes": self.successes, "n": self.n, "rate": self.value,
                "wilson_low": lo, "wilson_high": hi}


def _rate(frame) -> Rate:
    ran = frame[frame["status"] == "ok"]
    return Rate(int(ran["success"].sum()), int(len(ran)))


@dataclass
class Section:
    """One part of the report: a title, paragraphs, a table and/or an image."""

    title: str
    text: list[str] = field(default_factory=list)
    header: list[str] | None = None
    rows: list[list[str]] = field(default_factory=list)
    image: str | None = None


@dataclass
class Report:
    """The computed report (what report.md and report.html show)."""

    name: str
    folder: Path
    sections: list[Section]
    by_hand_type: dict[str, dict[str, Rate]]
    ranking: list[tuple[str, Rate]]
    files: list[Path] = field(default_factory=list)
    failures: list[dict] = field(default_factory=list)

    def to_dict(self) -> dict:
        """Plain-JSON summary: rates per hand and type, the ranking, the files written."""
        return {"name": self.name, "folder": str(self.folder),
                "by_hand_type": {h: {t: r.to_dict() for t, r in v.items()}
                                 for h, v in self.by_hand_type.items()},
                "ranking": [{"hand": h, **r.to_dict()} for h, r in self.ranking],
                "files": [str(p) for p in self.files], "failure_recordings": self.failures}

    def summary_text(self) -> str:
        """The ranking and the files written, for the terminal."""
        lines = [f"{self.name}: hands ranked by success rate (Wilson 95 %)"]
        lines += [f"  {k + 1}. {h:<10} {r.cell()}" for k, (h, r) in enumerate(self.ranking)]
        lines += [f"wrote {p}" for p in self.files]
        return "\n".join(lines)


# ---------------------------------------------------------------------- tables
def _types_in(frame) -> list[str]:
    present = set(frame["grasp_type"])
    return [t for t in GRASP_TYPES if t in present]


def _hands_in(frame) -> list[str]:
    return list(dict.fromkeys(frame["hand"]))


def _hand_type_rates(frame) -> dict[str, dict[str, Rate]]:
    out: dict[str, dict[str, Rate]] = {}
    for hand in _hands_in(frame):
        for grasp_type in _types_in(frame):
            part = frame[(frame["hand"] == hand) & (frame["grasp_type"] == grasp_type)]
            if len(part):
                out.setdefault(hand, {})[grasp_type] = _rate(part)
    return out


def _ranking(frame) -> list[tuple[str, Rate]]:
    rates = [(h, _rate(frame[frame["hand"] == h])) for h in _hands_in(frame)]
    return sorted(rates, key=lambda hr: (-(hr[1].value if hr[1].n else -1), hr[0]))


def _overlap_notes(ranking: list[tuple[str, Rate]]) -> list[str]:
    notes = []
    for (a, ra), (b, rb) in zip(ranking, ranking[1:], strict=False):
        if not (ra.n and rb.n):
            continue
        if ra.interval[0] <= rb.interval[1]:
            notes.append(f"{a} and {b}: the 95 % intervals overlap, so this order is not "
                         f"established by these trials (run more seeds to separate them).")
        else:
            notes.append(f"{a} ranks above {b} with non-overlapping 95 % intervals.")
    return notes


def _md_table(header: list[str], rows: list[list[str]]) -> list[str]:
    def clean(c):
        return str(c).replace("|", "\\|")

    out = ["| " + " | ".join(clean(h) for h in header) + " |",
           "| " + " | ".join("---" for _ in header) + " |"]
    out += ["| " + " | ".join(clean(c) for c in r) + " |" for r in rows]
    return out


def render_markdown(name: str, sections: list[Section]) -> str:
    """The report as Markdown."""
    lines = [f"# Experiment report: {name}", ""]
    for s in sections:
        lines += [f"## {s.title}", ""]
        for t in s.text:
            lines += [t, ""]
        if s.header:
            lines += [*_md_table(s.header, s.rows), ""]
        if s.image:
            lines += [f"![{s.title}]({s.image})", ""]
    return "\n".join(lines)


def render_html(name: str, sections: list[Section]) -> str:
    """The report as one HTML page with the same content as the Markdown."""
    e = html.escape
    parts = ["<!doctype html>", "<html><head><meta charset='utf-8'>",
             f"<title>Experiment report: {e(name)}</title>",
             "<style>body{font-family:sans-serif;max-width:70em;margin:2em auto}"
             "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:.2em .6em}"
             "th{background:#eee}img{max-width:100%}</style></head><body>",
             f"<h1>Experiment report: {e(name)}</h1>"]
    for s in sections:
        parts.append(f"<h2>{e(s.title)}</h2>")
        parts += [f"<p>{e(t)}</p>" for t in s.text]
        if s.header:
            parts.append("<table><tr>" + "".join(f"<th>{e(h)}</th>" for h in s.header) + "</tr>")
            parts += ["<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in r) + "</tr>"
                      for r in s.rows]
            parts.append("</table>")
        if s.image:
            parts.append(f"<p><img src='{e(s.image)}' alt='{e(s.title)}'></p>")
    parts.append("</body></html>")
    return "\n".join(parts)


# ---------------------------------------------------------------------- plots
#: Figures are written at this resolution (the sizes below are inches: about 1,100 px wide).
DPI = 150
#: Units of the sweepable parameters, for the sweep plots' x axis ("" = a pure number).
SUCCESS_AXIS = "success rate (%)"


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _legend_outside(ax, title: str) -> None:
    """The legend to the right of the plot, never over the data."""
    ax.legend(title=title, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
              frameon=False)


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=DPI, bbox_inches="tight")  # "tight": the outside legend is kept
    _plt().close(fig)
    return path


def plot_heatmap(rates: dict[str, dict[str, Rate]], path: Path) -> Path:
    """Hand x grasp type success heatmap, each cell annotated with rate and n."""
    import numpy as np

    plt = _plt()
    hands = list(rates)
    types = [t for t in GRASP_TYPES if any(t in v for v in rates.values())]
    grid = np.array([[rates[h][t].value if t in rates[h] else np.nan for t in types]
                     for h in hands], dtype=float)
    fig, ax = plt.subplots(figsize=(max(7.5, 1.6 * len(types) + 3), max(4.0, 0.9 * len(hands)
                                                                         + 2)))
    im = ax.imshow(grid * 100, vmin=0, vmax=100, cmap="RdYlGn", aspect="auto")
    ax.set_xticks(range(len(types)), types, rotation=20)
    ax.set_yticks(range(len(hands)), hands)
    ax.set_xlabel("grasp type")
    ax.set_ylabel("hand")
    for i, h in enumerate(hands):
        for j, t in enumerate(types):
            r = rates[h].get(t)
            label = "n/a" if r is None or not r.n else f"{100 * r.value:.0f} %\nn={r.n}"
            ax.text(j, i, label, ha="center", va="center", fontsize=10)
    fig.colorbar(im, ax=ax, label=SUCCESS_AXIS)
    ax.set_title("success rate per hand and grasp type")
    fig.tight_layout()
    return _save(fig, path)


def plot_bars(rates: dict[str, dict[str, Rate]], path: Path) -> Path:
    """Grouped bars: grasp types on x, one bar per hand, Wilson 95 % error bars."""
    import numpy as np

    plt = _plt()
    hands = list(rates)
    types = [t for t in GRASP_TYPES if any(t in v for v in rates.values())]
    width = 0.8 / max(1, len(hands))
    fig, ax = plt.subplots(figsize=(max(7.5, 1.6 * len(types) + 3), 4.8))
    for k, h in enumerate(hands):
        vals, lo, hi = [], [], []
        for t in types:
            r = rates[h].get(t)
            v = r.value if r is not None and r.n else np.nan
            a, b = r.interval if r is not None and r.n else (np.nan, np.nan)
            vals.append(100 * v)
            lo.append(100 * (v - a))
            hi.append(100 * (b - v))
        x = np.arange(len(types)) + (k - (len(hands) - 1) / 2) * width
        ax.bar(x, vals, width, yerr=[lo, hi], capsize=3, label=h)
    ax.set_xticks(range(len(types)), types, rotation=15)
    ax.set_ylim(0, 105)
    ax.set_xlabel("grasp type")
    ax.set_ylabel(f"{SUCCESS_AXIS}, bars: Wilson 95 % interval")
    ax.set_title("success rate per grasp type and hand")
    _legend_outside(ax, "hand")
    fig.tight_layout()
    return _save(fig, path)


def plot_epsilon(frame, path: Path) -> Path:
    """Epsilon (Ferrari-Canny L1) per hand, over trials with force closure."""
    plt = _plt()
    hands = _hands_in(frame)
    data = [frame[(frame["hand"] == h) & (frame["force_closure"] == True)]["epsilon"]  # noqa: E712
            .dropna().to_numpy() for h in hands]
    fig, ax = plt.subplots(figsize=(max(6.5, 1.4 * len(hands) + 3), 4.8))
    ax.boxplot([d if len(d) else [float("nan")] for d in data], tick_labels=hands)
    ax.set_xlabel("hand")
    ax.set_ylabel("epsilon, Ferrari-Canny L1 (dimensionless, unit contact forces)")
    ax.set_title("grasp quality of the trials with force closure")
    fig.tight_layout()
    return _save(fig, path)


def plot_sweep(frame, param: str, path: Path) -> Path:
    """Success vs one swept parameter, one curve per hand, with Wilson 95 % bars."""
    plt = _plt()
    col = f"param_{param}"
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for h in _hands_in(frame):
        part = frame[frame["hand"] == h]
        xs, ys, lo, hi = [], [], [], []
        for x in sorted(part[col].dropna().unique()):
            r = _rate(part[part[col] == x])
            if not r.n:
                continue
            a, b = r.interval
            xs.append(x)
            ys.append(100 * r.value)
            lo.append(100 * (r.value - a))
            hi.append(100 * (b - r.value))
        ax.errorbar(xs, ys, yerr=[lo, hi], marker="o", capsize=3, label=h)
    from graspsim.sim.parameters import PARAMETERS

    unit = PARAMETERS[param].unit if param in PARAMETERS else ""
    unit = "" if unit == "1" else unit  # a factor: the name says of what
    ax.set_xlabel(f"{param} ({unit})" if unit else param)
    ax.set_ylabel(f"{SUCCESS_AXIS}, bars: Wilson 95 % interval")
    ax.set_ylim(-5, 105)
    ax.set_title(f"success rate against {param}")
    _legend_outside(ax, "hand")
    fig.tight_layout()
    return _save(fig, path)


# ---------------------------------------------------------------------- the report
def planning_section(frame, results: Path) -> Section | None:
    """Where the plans came from and, for searched cases, what planning cost and gave."""
    if "plan_source" not in frame.columns:
        return None
    ran = frame[frame["status"] == "ok"]
    text = []
    for h in _hands_in(ran):
        counts = ran[ran["hand"] == h]["plan_source"].value_counts().to_dict()
        text.append(f"{h}: " + ", ".join(f"{n} trials with {src} plans"
                                        for src, n in sorted(counts.items())))
    rows = []
    for path in sorted((results / PLANS_DIR).glob("*.json")):
        try:
            data = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            continue
        info = data.get("search", {})
        part = ran[ran["plan_file"] == str(path)] if "plan_file" in ran.columns else ran[:0]
        held = _rate(part)
        rule = info.get("rule_success")
        rows.append([data.get("hand", "?"), data.get("object", "?"), data.get("grasp_type", "?"),
                     f"{info.get('stage1_s', 0) + info.get('stage2_s', 0):.1f}",
                     str(info.get("evaluations", "?")),
                     f"{data.get('success', 0):.2f}", "–" if rule is None else f"{rule:.2f}",
                     held.cell() if held.n else "–"])
    if rows:
        text.append("Searched cases: planning seconds and stage-1 candidates; stage-2 success "
                    "(verification seeds) of the chosen plan and of the rule plan; success of "
                    "the experiment's trials with the plan.")
    return Section("Plans", text, header=["hand", "object", "grasp type", "planning s",
                                          "candidates", "stage 2 plan", "stage 2 rule",
                                          "trials"] if rows else None, rows=rows)


def engines_section(frame) -> Section | None:
    """The two engines side by side (experiments/agreement.py), when the rows hold two."""
    from graspsim.experiments.agreement import engine_agreement

    agreement = engine_agreement(frame)
    if agreement is None:
        return None
    a, b = agreement.engines
    confusion = "; ".join(f"{va} -> {vb}: {n}" for (va, vb), n in
                          sorted(agreement.confusion.items(), key=lambda kv: -kv[1]))
    text = [f"{agreement.trials} trials ran in both {a} and {b}: the verdict (held, or the "
            f"phase the grasp was lost in) agrees in {agreement.agree} "
            f"({agreement.rate:.0%}), success in {agreement.success_agree}. Hand ranking "
            f"{'the same' if agreement.same_ranking else 'different'}: "
            f"{a} {' > '.join(agreement.rankings[a])}, {b} {' > '.join(agreement.rankings[b])}.",
            f"Verdicts ({a} -> {b}): {confusion}."]
    if agreement.cases:
        text.append("Cases that disagree most: " + "; ".join(
            f"{h}/{o}/{g} {d}/{n}" for h, o, g, d, n in agreement.cases[:8]) + ".")
    rows = []
    for hand, grasp in sorted(agreement.by_type[a]):
        cells = [Rate(*agreement.by_type[e][(hand, grasp)]).cell() for e in (a, b)]
        rows.append([hand, grasp, *cells])
    for hand in sorted(agreement.successes[a]):
        rows.append([hand, "all", *[Rate(*agreement.successes[e][hand]).cell() for e in (a, b)]])
    return Section(f"Engines: {a} vs {b}", text, header=["hand", "grasp type", a, b], rows=rows)


def replay_section(frame, limit: int = 20) -> Section | None:
    """The one command that re-runs each failing trial (the first ``limit`` by key)."""
    if "replay" not in frame.columns:
        return None
    ran = frame[(frame["status"] == "ok") & (~frame["success"].astype(bool))]
    ran = ran[ran["replay"].fillna("") != ""].sort_values("key")
    if not len(ran):
        return None
    lines = [f"{len(ran)} failing trials; each replays exactly with its command"
             + (f" (first {limit} shown; all are in the `replay` column)" if len(ran) > limit
                else "") + ":"]
    lines += [f"`{r['replay']}`  ({r['reason']})" for _, r in ran.head(limit).iterrows()]
    return Section("Replaying failing trials", lines)


def build_sections(frame, manifest: dict, out: Path, files: list[Path],
                   results: Path | None = None) -> tuple[list[Section], dict, list]:
    """Compute every section (and write its plots into ``out``)."""
    sections = []
    statuses = frame["status"].value_counts().to_dict()
    hands, types = _hands_in(frame), _types_in(frame)
    spec = manifest.get("spec", {})
    sections.append(Section("Experiment", [
        f"{len(frame)} trials stored: {statuses.get('ok', 0)} ran, "
        f"{statuses.get('not_supported', 0)} not supported by the hand, "
        f"{statuses.get('failed', 0)} failed with an error. Hands: {', '.join(hands)}; "
        f"seeds per combination: {len(spec.get('seeds', []))}; spec hash "
        f"{manifest.get('spec_hash')}; graspsim {manifest.get('graspsim_version')}.",
        "Success = the object held through lift, hold and (except hook grips) all six "
        "disturbance directions. Cells: rate [Wilson 95 % interval] and n trials."]))

    rates = _hand_type_rates(frame)
    rows = [[h, *[rates[h][t].cell() if t in rates[h] and rates[h][t].n else
                  ("not supported" if t in rates[h] else "–") for t in types],
             _rate(frame[frame["hand"] == h]).cell()] for h in hands]
    files.append(plot_heatmap(rates, out / "heatmap.png"))
    sections.append(Section("Success per hand and grasp type", header=["hand", *types, "all"],
                            rows=rows, image="heatmap.png"))
    files.append(plot_bars(rates, out / "bars.png"))
    sections.append(Section("Success per grasp type, grouped by hand", image="bars.png"))

    pairs = sorted(frame[["object", "grasp_type"]].drop_duplicates().values.tolist())
    obj_rows = []
    for obj, grasp_type in pairs:
        cells = []
        for h in hands:
            part = frame[(frame["hand"] == h) & (frame["object"] == obj)
                         & (frame["grasp_type"] == grasp_type)]
            r = _rate(part)
            cells.append(r.cell() if r.n else ("not supported" if len(part) else "–"))
        obj_rows.append([obj, grasp_type, *cells])
    sections.append(Section("Success per object", header=["object", "grasp type", *hands],
                            rows=obj_rows))

    ran = frame[frame["status"] == "ok"]
    fails = ran[~ran["success"].astype(bool)]
    reasons = sorted(set(fails["reason"]))
    reason_rows = [[h, *[str(int(((fails["hand"] == h) & (fails["reason"] == r)).sum()))
                         for r in reasons]] for h in hands]
    errors = frame[frame["status"] == "failed"]
    text = [] if reasons else ["No trial that ran failed."]
    if len(errors):
        text.append(f"{len(errors)} trials failed with an error (not counted above): "
                    + "; ".join(sorted(set(errors["error"])))[:500])
    sections.append(Section("Failure reasons", text, header=["hand", *reasons] if reasons
                            else None, rows=reason_rows if reasons else []))

    eps_rows = []
    for h in hands:
        part = ran[ran["hand"] == h]
        closed = part[part["force_closure"] == True]  # noqa: E712
        eps = closed["epsilon"].dropna()
        q = eps.quantile([0.25, 0.5, 0.75]).tolist() if len(eps) else [math.nan] * 3
        eps_rows.append([h, f"{len(closed)}/{len(part)}", *[f"{v:.4f}" for v in q]])
    files.append(plot_epsilon(ran, out / "epsilon.png"))
    sections.append(Section(
        "Epsilon (analytic grasp quality)",
        ["Ferrari–Canny L1 epsilon of the contacts at the end of closing, over trials with "
         "force closure (epsilon < 0 means no force closure)."],
        header=["hand", "force closure", "epsilon q25", "median", "q75"], rows=eps_rows,
        image="epsilon.png"))

    for param in sorted(spec.get("sweep", {})):
        col = f"param_{param}"
        values = sorted(frame[col].dropna().unique())
        sweep_rows = [[h, *[_rate(frame[(frame["hand"] == h) & (frame[col] == v)]).cell()
                            for v in values]] for h in hands]
        files.append(plot_sweep(frame, param, out / f"sweep_{param}.png"))
        sections.append(Section(f"Sweep: success vs {param}",
                                header=["hand", *[f"{param}={v:g}" for v in values]],
                                rows=sweep_rows, image=f"sweep_{param}.png"))

    ranking = _ranking(frame)
    sections.append(Section(
        "Ranking of hands", _overlap_notes(ranking), header=["rank", "hand", "success"],
        rows=[[str(k + 1), h, r.cell()] for k, (h, r) in enumerate(ranking)]))
    for extra in (planning_section(frame, results) if results is not None else None,
                  engines_section(frame), replay_section(frame)):
        if extra is not None:
            sections.append(extra)
    return sections, rates, ranking


def row_key(row) -> TrialKey:
    """The TrialKey of a stored row (its ``key`` column)."""
    parts = json.loads(row["key"])
    params = tuple((n, float(v)) for n, v in parts[4])
    engine = parts[5] if len(parts) > 5 else DEFAULT_ENGINE
    return TrialKey(row["hand"], row["object"], row["grasp_type"], int(row["seed_index"]),
                    params, engine)


def row_request(row, manifest: dict):
    """The trial request that re-runs a stored row exactly (its plan file when it has one)."""
    from graspsim.experiments.executors import key_request
    from graspsim.seeds import trial_seed

    spec = manifest.get("spec", {})
    key = row_key(row)
    if trial_seed(key) != int(row["seed"]):
        raise GraspSimError(f"{row['key']}: stored seed {row['seed']} is not this "
                            f"graspsim's key seed (results of another version?)")
    plan = row.get("plan_file") or spec.get("plan", "rule")
    return key_request(spec.get("hands", {}).get(row["hand"], row["hand"]),
                       spec.get("objects", {}).get(row["object"], row["object"]), key,
                       spec.get("trial", {}), plan)


def rerun_failures(frame, manifest: dict, out: Path, k: int) -> list[dict]:
    """Re-run the first ``k`` failing trials (by key) with a rerun recording each."""
    from graspsim.log.trial import write_trial_rrd
    from graspsim.sim.request import TrialRunner
    from graspsim.sim.trace import TraceRecorder

    fails = frame[(frame["status"] == "ok") & (~frame["success"].astype(bool))]
    fails = fails.sort_values("key").head(k)
    folder = out / "failures"
    folder.mkdir(exist_ok=True)
    done = []
    for _, row in fails.iterrows():
        request = row_request(row, manifest)
        key = row_key(row)
        name = f"{row['hand']}_{row['object']}_{row['grasp_type']}_s{row['seed_index']}"
        if key.params:
            name += "_" + "_".join(f"{n}{v:g}" for n, v in key.params)
        path = folder / f"{name}.rrd"
        with TrialRunner() as runner:
            recorder = TraceRecorder(runner.world(request))
            result = runner.run(request, observer=recorder.observer())
            write_trial_rrd(path, runner.hand(request.hand), recorder.trace(), result,
                            runner.object(request.object))
        done.append({"key": row["key"], "rrd": str(path), "stored_reason": row["reason"],
                     "rerun_reason": result.reason or "",
                     "reproduced": (result.reason or "") == row["reason"]})
    return done


def write_report(results: str | os.PathLike, out: str | os.PathLike, rrd_failures: int = 0,
                 force: bool = False) -> Report:
    """Write report.md, report.html and the plots of a results folder into ``out``."""
    results, out = Path(results), Path(out)
    manifest = read_manifest(results)
    frame = read_results(results)
    if rrd_failures < 0:
        raise GraspSimError(f"--rrd-failures: expected >= 0, got {rrd_failures}")
    if out.exists() and any(out.iterdir()) and not force:
        raise GraspSimError(f"{out}: exists and is not empty; use --force to replace the "
                            f"report or choose another folder")
    out.mkdir(parents=True, exist_ok=True)
    with FolderLock(out):
        files: list[Path] = []
        sections, rates, ranking = build_sections(frame, manifest, out, files, results)
        failures = []
        if rrd_failures:
            failures = rerun_failures(frame, manifest, out, rrd_failures)
            sections.append(Section(
                "Failing trials recorded for rerun",
                [f"Open one with `graspsim view {out}/failures/FILE.rrd`."],
                header=["trial", "recording", "stored reason", "re-run reason"],
                rows=[[f["key"], Path(f["rrd"]).name, f["stored_reason"], f["rerun_reason"]]
                      for f in failures]))
        name = manifest.get("name", results.name)
        (out / "report.md").write_text(render_markdown(name, sections))
        (out / "report.html").write_text(render_html(name, sections))
        files = [out / "report.md", out / "report.html", *files]
    return Report(name, out, sections, rates, ranking, files, failures)
