"""``graspsim design run``: the base hand, then designs until the budget, then held-out scores.

Designs run one after another (so the history is the same for the same seeds whatever the
backend); each design's trials run on the experiment engine's local pool or Ray (``jobs``).
Everything is stored as it finishes: the Optuna study (SQLite), one history line per design,
each design's experiment rows. A stop signal ends the run cleanly: the design in progress is
queued again for the next run (its stored trials are kept), and the message says what was kept.
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from graspsim.design import folder as files
from graspsim.design.evaluate import REJECTED, evaluate_base, evaluate_design
from graspsim.design.objective import Engine, score_hand
from graspsim.design.objectsets import heldout_objects, training_objects
from graspsim.design.spec import DesignSpec
from graspsim.design.study import (
    finished,
    open_study,
    optuna_module,
    propose,
    recover_stale,
)
from graspsim.errors import GraspSimError
from graspsim.safety import interrupts_deferred


@dataclass
class DesignSummary:
    """What a run did."""

    folder: Path
    budget: int
    before: int = 0  # designs finished by earlier runs
    ran: int = 0  # designs finished by this run
    pruned: int = 0
    rejected: int = 0
    requeued: list[str] = field(default_factory=list)  # left running by a killed run
    best: dict | None = None
    base: dict | None = None
    heldout: dict = field(default_factory=dict)
    seconds: float = 0.0

    def text(self) -> str:
        """A few lines for the user."""
        lines = [f"{self.before + self.ran}/{self.budget} designs in {self.folder} "
                 f"({self.ran} run now, {self.before} before; {self.pruned} pruned, "
                 f"{self.rejected} rejected by constraints; {self.seconds:.0f} s)"]
        if self.requeued:
            lines.append(f"resumed {', '.join(self.requeued)} (left running by a stopped run)")
        if self.base is not None and self.best is not None:
            lines.append(f"training success: base {100 * self.base['success']:.0f} %, best "
                         f"{self.best['design']} {100 * self.best['success']:.0f} % "
                         f"(score {self.best['score']:.3f})")
        for name, tally in self.heldout.items():
            lines.append(f"held-out success of {name}: {100 * tally['rate']:.0f} % "
                         f"({tally['successes']}/{tally['trials']})")
        return "\n".join(lines)


def _say(quiet: bool, text: str) -> None:
    if not quiet:
        print(text, file=sys.stderr, flush=True)


def _event(root: Path, kind: str, design: str, **extra) -> None:
    files.append_line(root / files.EVENTS, {"event": kind, "design": design, "pid": os.getpid(),
                                            "time": round(time.time(), 3), **extra})


def _rewrite_history(root: Path, study) -> list[dict]:
    """history.jsonl from the study's finished designs (after a kill it may lack the last)."""
    rows = [t.user_attrs["outcome"] for t in finished(study) if "outcome" in t.user_attrs]
    path = root / files.HISTORY
    with files.atomic_output(path) as tmp:
        tmp.write_text("".join(json.dumps(r, sort_keys=True) + "\n" for r in rows))
    return rows


def ranked(rows: list[dict]) -> list[dict]:
    """Finished designs that ran to the end, best score first (ties: earlier first)."""
    full = [r for r in rows if not r["rejected"] and not r["pruned"]]
    return sorted(full, key=lambda r: -r["score"])


def _one_design(spec: DesignSpec, study, root: Path, engine: Engine, quiet: bool,
                summary: DesignSummary, optuna) -> None:
    trial, k, name = propose(spec, study)
    values = dict(trial.params)
    _event(root, "start", name, values=values, trial=trial.number)

    def after(step: int, score: float) -> bool:
        # a stop signal waits for the study database's transaction, then stops the design
        with interrupts_deferred() as late:
            trial.report(score, step)
            prune = trial.should_prune()
        if late:
            raise late[0]
        return not prune

    try:
        out = evaluate_design(spec, values, name, root, engine, after)
    except KeyboardInterrupt:
        with interrupts_deferred():
            try:
                study.tell(trial.number, state=optuna.trial.TrialState.FAIL)
                study.enqueue_trial(values, user_attrs={"design": name})
            except Exception:  # noqa: BLE001 - the stop goes on: the design stays running
                pass  # in the study, and the next run queues it again as after kill -9
        _event(root, "interrupted", name)
        raise
    record = out.to_dict()
    trial.set_user_attr("outcome", record)
    if out.pruned:
        study.tell(trial, state=optuna.trial.TrialState.PRUNED)
        summary.pruned += 1
    else:
        study.tell(trial, out.score if not out.rejected else REJECTED)
        summary.rejected += bool(out.rejected)
    files.append_line(root / files.HISTORY, record)
    _event(root, "finish", name, score=out.score)
    summary.ran += 1
    state = ("rejected: " + out.rejected if out.rejected else
             f"pruned after {out.objects_run} object(s)" if out.pruned else
             f"score {out.score:.3f}")
    _say(quiet, f"design {name} ({k + 1}/{summary.budget}): success "
                f"{100 * out.tally.rate:.0f} % of {out.tally.trials} trials; {state}")


def _heldout(spec: DesignSpec, root: Path, engine: Engine, rows: list[dict],
             quiet: bool) -> dict:
    """Score the base and the finalists on the held-out objects (heldout.json)."""
    objects = heldout_objects(spec, root)
    if not objects:
        return {}
    from graspsim.hands import load_hand

    done = files.read_json(root / files.HELDOUT, {}) or {}
    key = spec.heldout_key()
    finalists = [r["design"] for r in ranked(rows)[:spec.finalists]]
    out = {}
    for name in ["base", *finalists]:
        if done.get(name, {}).get("key") == key:
            out[name] = done[name]
            continue
        hand = (load_hand(spec.base).source.parent if name == "base"
                else root / "hands" / name)
        tally, _ = score_hand(spec, hand, objects, spec.heldout_seeds, spec.heldout_grasp_types,
                              root / "heldout" / key / name, engine)
        out[name] = {**tally.to_dict(), "objects": list(objects), "seeds": spec.heldout_seeds,
                     "key": key}
        files.write_json(root / files.HELDOUT, {**done, **out})
        _say(quiet, f"held-out: {name} {100 * tally.rate:.0f} % of {tally.trials} trials")
    files.write_json(root / files.HELDOUT, out)  # the scores of these settings only
    return out


def _start_ray(engine: Engine):
    """Start one local Ray (or join the cluster) for the whole run; None for the pool."""
    if engine.backend != "ray":
        return None
    os.environ.setdefault("RAY_AUTH_MODE", "disabled")
    try:
        import ray
    except ImportError:
        raise GraspSimError("--backend ray needs ray: pip install 'graspsim[ray]'") from None
    if ray.is_initialized():
        return None
    if engine.address:
        ray.init(address=engine.address, log_to_driver=False)
    else:
        ray.init(num_cpus=engine.jobs, include_dashboard=False, log_to_driver=False)
    return ray


def run_design_study(spec: DesignSpec, out: str | Path, budget: int | None = None,
                     engine: Engine | None = None, force: bool = False,
                     quiet: bool = False) -> DesignSummary:
    """Run (or resume) the study of ``spec`` in ``out`` until ``budget`` designs finished."""
    engine = engine or Engine()
    budget = spec.designs if budget is None else budget
    if budget < 1:
        raise GraspSimError(f"--budget: expected >= 1, got {budget}")
    if engine.jobs < 1:
        raise GraspSimError(f"--jobs: expected >= 1, got {engine.jobs}")
    optuna = optuna_module()
    start = time.perf_counter()
    folder = files.StudyFolder(out, spec).open(force=force)
    root = folder.root
    summary = DesignSummary(root, budget)
    ray = None
    try:
        study = open_study(spec, files.storage_url(root))
        summary.requeued = recover_stale(study)
        rows = _rewrite_history(root, study)
        summary.before = len(rows)
        ray = _start_ray(engine)
        base = files.read_json(root / files.BASE)
        if base is None:
            _say(quiet, f"scoring the base hand {spec.base} on "
                        f"{len(training_objects(spec, root))} object(s)")
            base = evaluate_base(spec, root, engine).to_dict()
            files.write_json(root / files.BASE, base)
        summary.base = base
        while len(finished(study)) < budget:
            _one_design(spec, study, root, engine, quiet, summary, optuna)
        rows = _rewrite_history(root, study)
        best = ranked(rows)
        summary.best = best[0] if best else None
        summary.heldout = _heldout(spec, root, engine, rows, quiet)
    except KeyboardInterrupt as exc:
        from graspsim.safety import with_kept

        done = summary.before + summary.ran
        raise with_kept(exc, f"kept {done} finished design(s) in {root / files.STUDY_DB} and "
                             f"their trials; the same command resumes the study") from None
    finally:
        if ray is not None:
            ray.shutdown()
        folder.close()
        summary.seconds = time.perf_counter() - start
    return summary
