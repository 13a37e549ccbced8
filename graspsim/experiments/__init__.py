"""Batch grasp experiments: spec, per-key seeds, executors (local pool, Ray), results, report."""

from graspsim.experiments.seeds import key_seed, trial_seed
from graspsim.experiments.spec import ExperimentSpec, TrialKey, expand, load_experiment
from graspsim.experiments.store import read_results

__all__ = ["ExperimentSpec", "TrialKey", "expand", "key_seed", "load_experiment",
           "read_results", "trial_seed"]
