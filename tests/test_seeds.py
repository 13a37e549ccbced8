"""Per-key seeds: a function of the key alone."""

import numpy as np

from graspsim.experiments.spec import TrialKey
from graspsim.seeds import key_rng, key_seed, session_trial_seed, trial_seed


def test_key_seed_is_fixed_by_the_key():
    # a fixed value: the derivation must not change silently (stored seeds would go stale)
    assert key_seed("trial", "bh3", "can_66", "cylindrical", 0, []) == key_seed(
        "trial", "bh3", "can_66", "cylindrical", 0, [])
    assert key_seed("a", 1) == 547670949910600682
    assert 0 <= key_seed("x") < 2 ** 63


def test_every_part_of_the_key_changes_the_seed():
    base = TrialKey("bh3", "can_66", "cylindrical", 0, (("accel", 9.81),))
    variants = [TrialKey("sah", "can_66", "cylindrical", 0, (("accel", 9.81),)),
                TrialKey("bh3", "box_70", "cylindrical", 0, (("accel", 9.81),)),
                TrialKey("bh3", "can_66", "power", 0, (("accel", 9.81),)),
                TrialKey("bh3", "can_66", "cylindrical", 1, (("accel", 9.81),)),
                TrialKey("bh3", "can_66", "cylindrical", 0, (("accel", 4.9),)),
                TrialKey("bh3", "can_66", "cylindrical", 0, ())]
    seeds = {trial_seed(k) for k in [base, *variants]}
    assert len(seeds) == 1 + len(variants)


def test_seed_does_not_depend_on_what_else_is_drawn():
    keys = [TrialKey(h, "can_66", "cylindrical", s) for h in ("bh3", "sah") for s in range(5)]
    forward = {k: trial_seed(k) for k in keys}
    np.random.default_rng(0).shuffle(keys)
    assert {k: trial_seed(k) for k in keys} == forward


def test_session_seed_and_rng():
    a = session_trial_seed(0, "demo01/hook_01.csv", 0, "bh3")
    assert a == session_trial_seed(0, "demo01/hook_01.csv", 0, "bh3")
    others = {session_trial_seed(1, "demo01/hook_01.csv", 0, "bh3"),
              session_trial_seed(0, "demo02/hook_01.csv", 0, "bh3"),
              session_trial_seed(0, "demo01/hook_01.csv", 1, "bh3"),
              session_trial_seed(0, "demo01/hook_01.csv", 0, "sah")}
    assert a not in others and len(others) == 4
    assert key_rng("a", 1).integers(1 << 30) == np.random.default_rng(key_seed("a", 1)).integers(
        1 << 30)
