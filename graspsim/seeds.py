"""Per-trial seeds derived from what identifies a trial, never from what else runs.

A key (any JSON-able list of strings and numbers) is hashed with SHA-256; the digest's words
are the entropy of a ``numpy.random.SeedSequence``, whose first 63 bits are the trial's seed.
The seed is a plain integer, so ``graspsim trial --seed SEED`` reproduces a stored trial.
"""

from __future__ import annotations

import hashlib
import json

import numpy as np


def key_seed(*parts: object) -> int:
    """A 63-bit seed that depends only on ``parts`` (strings, numbers, lists of them)."""
    text = json.dumps(list(parts), separators=(",", ":"), sort_keys=True)
    digest = hashlib.sha256(text.encode()).digest()
    entropy = [int.from_bytes(digest[i:i + 4], "little") for i in range(0, 32, 4)]
    state = np.random.SeedSequence(entropy).generate_state(2, np.uint32)
    return int((int(state[0]) | (int(state[1]) << 32)) & ((1 << 63) - 1))


def key_rng(*parts: object) -> np.random.Generator:
    """A generator seeded by ``key_seed(*parts)``."""
    return np.random.default_rng(key_seed(*parts))


def trial_seed(key) -> int:
    """The seed of an experiment trial (a TrialKey): its hand, object, type, seed and params."""
    return key_seed("trial", key.hand, key.object, key.grasp_type, key.seed_index,
                    [[k, float(v)] for k, v in key.params])


def session_trial_seed(base_seed: int, recording: str, grasp_index: int, hand: str) -> int:
    """The seed of a glove session's trial: (session seed, recording, grasp in it, hand)."""
    return key_seed("session", int(base_seed), recording, int(grasp_index), hand)
