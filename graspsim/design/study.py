"""The Optuna side of a design study: distributions, seeded samplers, pruner, storage.

The sampler is rebuilt before each design with a seed drawn from the spec's seed and the
number of designs finished so far, so the k-th design depends only on the spec and the
history before it: a study resumed after ``kill -9`` proposes what an uninterrupted one
would have. A design left running by a killed writer is marked failed and queued again with
the same values under the same name (its stored trials are reused).
"""

from __future__ import annotations

import numpy as np

from graspsim.design.spec import DesignSpec
from graspsim.errors import GraspSimError

#: States of a trial that count against the budget.
FINISHED = ("COMPLETE", "PRUNED")


def optuna_module():
    """The optuna module (an optional extra: ``pip install 'graspsim[design]'``)."""
    try:
        import optuna
    except ImportError:
        raise GraspSimError("graspsim design needs optuna: pip install 'graspsim[design]'") \
            from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


def distributions(spec: DesignSpec) -> dict:
    """One Optuna distribution per parameter (integers for motor counts)."""
    optuna = optuna_module()
    out = {}
    for p in spec.parameters:
        if p.integer:
            out[p.name] = optuna.distributions.IntDistribution(int(p.low), int(p.high), log=p.log)
        else:
            out[p.name] = optuna.distributions.FloatDistribution(p.low, p.high, log=p.log)
    return out


def sampler_seed(seed: int, k: int) -> int:
    """The sampler's seed for the k-th design of a study seeded ``seed``."""
    return int(np.random.SeedSequence([seed, k]).generate_state(1)[0])


def make_sampler(spec: DesignSpec, k: int):
    """The spec's sampler, seeded for its k-th design."""
    optuna = optuna_module()
    seed = sampler_seed(spec.seed, k)
    if spec.sampler == "tpe":
        return optuna.samplers.TPESampler(seed=seed, n_startup_trials=max(spec.startup, 1))
    if spec.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    try:
        import cmaes  # noqa: F401 - optuna's CMA-ES sampler needs it
    except ImportError:
        raise GraspSimError(f"{spec.source}: optimiser.sampler: cmaes needs the cmaes package "
                            "(pip install 'graspsim[design]')") from None
    return optuna.samplers.CmaEsSampler(seed=seed, n_startup_trials=spec.startup,
                                        warn_independent_sampling=False)


def make_pruner(spec: DesignSpec):
    """A median pruner after ``prune_after`` objects (none when 0)."""
    optuna = optuna_module()
    if spec.prune_after == 0:
        return optuna.pruners.NopPruner()
    return optuna.pruners.MedianPruner(n_startup_trials=max(spec.startup, 1),
                                       n_warmup_steps=spec.prune_after)


def open_study(spec: DesignSpec, storage: str):
    """Create or load the study (maximising the score) in ``storage``."""
    optuna = optuna_module()
    return optuna.create_study(study_name=spec.name, storage=storage, direction="maximize",
                               sampler=make_sampler(spec, 0), pruner=make_pruner(spec),
                               load_if_exists=True)


def finished(study) -> list:
    """The trials that count against the budget, in order."""
    optuna = optuna_module()
    states = tuple(getattr(optuna.trial.TrialState, s) for s in FINISHED)
    return study.get_trials(deepcopy=False, states=states)


def propose(spec: DesignSpec, study):
    """Ask for the next design: (the trial, its index k among finished designs, its name)."""
    k = len(finished(study))
    study.sampler = make_sampler(spec, k)
    trial = study.ask(distributions(spec))
    name = trial.user_attrs.get("design") or f"d{k:04d}"
    trial.set_user_attr("design", name)
    return trial, k, name


def recover_stale(study) -> list[str]:
    """Mark designs left running (by a killed writer) failed and queue them again with the
    same values and name; returns their names."""
    optuna = optuna_module()
    names = []
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        name = t.user_attrs.get("design")
        study.tell(t.number, state=optuna.trial.TrialState.FAIL)
        if name and t.params:
            study.enqueue_trial(dict(t.params), user_attrs={"design": name})
            names.append(name)
    return names
