"""Mutation check: break the code that decides results, one bug at a time, and see the tests fail.

Each mutation is a small edit written the way a real bug looks (a flipped sign, a lost term,
a boundary off by one, a check left out). The script copies the project into a temporary
folder once, applies one mutation there, runs the tests that guard that module (pytest
imports the copy, not the installed checkout), and restores the file. A mutation is *caught*
when those tests fail or time out; it *survives* when they all pass.

    .venv/bin/python bench/mutations.py            # every mutation (make mutate)
    .venv/bin/python bench/mutations.py --list     # the list only
    .venv/bin/python bench/mutations.py -k verdict # mutations whose id contains "verdict"

Prints a table and a final JSON line ``{"mutations": N, "caught": K, "survived": [...]}``.
Exit code 1 when a mutation survives or no longer applies (its code changed: update it).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COPIED = ("graspsim", "tests", "models", "objects", "classifiers", "recordings",
          "experiments", "designs", "pyproject.toml")
#: seconds per test run of one mutation; a mutation that makes the code hang is caught by it
RUN_TIMEOUT = 600


@dataclass(frozen=True)
class Mutation:
    """One deliberate bug: replace ``old`` (found exactly once) by ``new`` in ``path``."""

    id: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]
    what: str


M = Mutation
TRIAL_TESTS = ("tests/sim/test_verdict.py", "tests/sim/test_disturbance.py",
               "tests/sim/test_trial.py")
IMPORT_INFERENCE = ("tests/handimport/test_import_inference.py",)
IMPORT_OFFSETS = ("tests/handimport/test_import_offsets.py",)
IMPORT_CHOICE = ("tests/handimport/test_import_choice.py",)
DESIGN_TESTS = ("tests/design/test_study.py", "tests/design/test_build.py",
                "tests/design/test_design_spec.py")
DRAW_TESTS = ("tests/design/test_draws.py", "tests/design/test_objectsets.py")
REPORT_TESTS = ("tests/experiments/test_report.py",)
STORE_TESTS = ("tests/experiments/test_row_units.py", "tests/experiments/test_store_integrity.py",
               "tests/experiments/test_run.py", "tests/experiments/test_resume_grow.py")
SAFETY_TESTS = ("tests/test_safety.py",)
READER_TESTS = ("tests/glove/test_raw_range.py", "tests/glove/test_block_reader.py",
                "tests/glove/test_glove_recordings.py")
LOADING_TESTS = ("tests/glove/test_calibration_lookup.py", "tests/pipeline/test_pipeline.py")
STRETCH_TESTS = ("tests/glove/test_stretch_protocol.py",)
ESTIMATE_TESTS = ("tests/estimate/test_angle_filter.py",
                  "tests/estimate/test_stretch_estimation.py")
PERSONAL_TESTS = ("tests/estimate/test_personal_observation.py",)
PLAN_TESTS = ("tests/sim/test_plan_file.py", "tests/sim/test_request.py")
SEARCH_TESTS = ("tests/sim/test_search.py", "tests/sim/test_stage1_agreement.py")
MUTATIONS: tuple[Mutation, ...] = (
    # -- trial verdicts -----------------------------------------------------------------------
    M("verdict-boundary", "graspsim/sim/verdict.py",
      "return displacement < max_displacement and", "return displacement <= max_displacement and",
      TRIAL_TESTS, "a displacement exactly at the limit counts as held"),
    M("verdict-ignores-contact", "graspsim/sim/verdict.py",
      "    if in_contact and within_limits(", "    if within_limits(",
      TRIAL_TESTS, "a lifted object that lost every contact still counts as held"),
    M("verdict-all-directions-held", "graspsim/sim/verdict.py",
      "if result is None or not result.held:", "if result is None:",
      TRIAL_TESTS, "every disturbance direction reported as held"),
    M("trial-limit-20cm", "graspsim/sim/trial.py",
      "max_displacement: float = 0.02", "max_displacement: float = 0.2",
      TRIAL_TESTS, "the displacement limit raised from 2 cm to 20 cm"),
    M("trial-rotation-in-radians", "graspsim/sim/disturbance.py",
      "return shift, float(np.degrees(turn))", "return shift, float(turn)",
      TRIAL_TESTS, "rotation measured in radians, compared with a limit in degrees"),
    M("trial-no-hold-phase", "graspsim/sim/trial.py",
      "control.hold_palm(world, int(round(cfg.hold_time / dt)))", "control.hold_palm(world, 0)",
      TRIAL_TESTS, "the hold after the lift skipped"),
    M("trial-close-ignores-effort", "graspsim/sim/trial.py",
      "_, touched = control.close_until_stall(world, plan.closed, cfg.effort_scale,",
      "_, touched = control.close_until_stall(world, plan.closed, 1.0,",
      TRIAL_TESTS, "closing at full motor torque whatever effort_scale says"),
    # -- disturbance -------------------------------------------------------------------------
    M("disturbance-minus-z-flipped", "graspsim/sim/disturbance.py",
      '"+z": (0, 0, 1), "-z": (0, 0, -1)}', '"+z": (0, 0, 1), "-z": (0, 0, 1)}',
      ("tests/sim/test_disturbance.py",), "the -z push goes up"),
    M("disturbance-force-without-mass", "graspsim/sim/disturbance.py",
      "object_force=world.object_mass() * accel * push_vector(name)",
      "object_force=accel * push_vector(name)",
      ("tests/sim/test_disturbance.py",), "a force of a newtons instead of m*a"),
    # -- grasp quality -----------------------------------------------------------------------
    M("quality-cone-without-mu", "graspsim/sim/quality.py",
      "+ mu * (np.cos(angles)", "+ (np.cos(angles)",
      ("tests/sim/test_quality.py",), "friction cone edges ignore the friction coefficient"),
    M("quality-closure-any-facet", "graspsim/sim/quality.py",
      "if np.all(offsets < 0):", "if np.any(offsets < 0):",
      ("tests/sim/test_quality.py",), "force closure when the origin is inside any facet"),
    # -- issue 12: soft fingers, grip force, symmetry, search -------------------------------
    M("symmetry-ignores-tilt", "graspsim/sim/symmetry.py",
      "return float((rot * twist.inv()).magnitude())", "return 0.0",
      ("tests/sim/test_symmetry.py",), "a symmetric object's tilt no longer counts either"),
    M("symmetry-never", "graspsim/sim/symmetry.py",
      'return Symmetry("sphere")', "return NO_SYMMETRY",
      ("tests/sim/test_symmetry.py",), "a sphere's spin counts as rotation"),
    M("grip-force-ignores-fingers", "graspsim/sim/grip.py",
      "return safety * mass * (gravity + load_accel) / (mu * n_fingers)",
      "return safety * mass * (gravity + load_accel) / mu",
      ("tests/sim/test_grip.py",), "every finger sized to carry the whole load"),
    M("grip-force-not-shared", "graspsim/sim/grip.py",
      "share = force / len(fingers[links[c.link][0]])  # the finger's force over its points",
      "share = force  # the finger's force over its points",
      ("tests/sim/test_grip.py", "tests/sim/test_library_plans.py"),
      "each contact point of a finger presses with the whole finger's force"),
    M("rig-spinning-combination", "graspsim/sim/pinch_rig.py",
      "return s_a * mu_b + s_b * mu_a", "return s_a * s_b",
      ("tests/sim/test_grip.py",), "the soft-finger limit computed with the wrong combination"),
    M("search-accepts-collision", "graspsim/sim/stage1.py",
      "            if c_obj[i] < 0:\n                reasons[i] = REJECT_START_OBJECT\n",
      "            if False:\n                reasons[i] = REJECT_START_OBJECT\n",
      ("tests/sim/test_search.py", "tests/sim/test_stage1_agreement.py"),
      "a pre-shaped hand starting in collision with the object is scored"),
    M("search-stage2-one-seed", "graspsim/sim/search.py",
      "c.outcomes = [trial(c.plan, seed * 1000 + s) for s in range(seeds)]",
      "c.outcomes = [trial(c.plan, seed * 1000) for s in range(seeds)]",
      ("tests/sim/test_search.py",), "every stage-2 seed of a candidate is the same seed"),

    # -- controller --------------------------------------------------------------------------
    M("control-squeeze-outward", "graspsim/sim/control.py",
      "return hand.expand(q_now[ind] + way * amount)",
      "return hand.expand(q_now[ind] - way * amount)",
      TRIAL_TESTS, "the squeeze opens the fingers"),
    M("control-stall-any-joint", "graspsim/sim/control.py",
      "np.max(np.abs(world.joint_velocities())) < stall_velocity",
      "np.min(np.abs(world.joint_velocities())) < stall_velocity",
      TRIAL_TESTS, "closing stops as soon as one joint is slow"),
    # -- glove protocol ----------------------------------------------------------------------
    M("parser-dropped-rounds-down", "graspsim/glove/protocol.py",
      "self.dropped += max(1, -(-skipped // size))  # ceil",
      "self.dropped += max(1, skipped // size)",
      ("tests/glove/test_glove_protocol.py", "tests/glove/test_glove_serial.py"),
      "lost records counted rounding down"),
    M("parser-resync-skips-zero-check", "graspsim/glove/protocol.py",
      "return (self._is_header[b[p]] and b[end] == 0\n"
      "                and b.find(b\"\\x00\", p + 1, end) < 0)",
      "return (self._is_header[b[p]] and b[end] == 0)",
      ("tests/glove/test_glove_protocol.py", "tests/glove/test_glove_serial.py"),
      "resync accepts a record with a terminator inside it"),
    M("parser-resync-never-advances", "graspsim/glove/protocol.py",
      "                return p, True\n            p += 1",
      "                return p, True\n            p += 0",
      ("tests/glove/test_glove_protocol.py",), "resync loops forever on a bad candidate"),
    M("reader-swallows-glove-error", "graspsim/glove/background.py",
      "            if not self._stop.is_set():\n                self._error = exc",
      "            if not self._stop.is_set():\n                self._error = None",
      ("tests/glove/test_background.py",), "a glove timeout read ahead ends the stream silently"),
    M("reader-thread-not-used", "graspsim/pipeline/sources.py",
      "        frames = itertools.islice(_until_stall(reader), len(values))",
      "        frames = itertools.islice(_until_stall(glove), len(values))",
      ("tests/pipeline/test_pipeline.py",),
      "the emulated glove read inline: records lost while a trial runs"),
    # -- calibration -------------------------------------------------------------------------
    M("calibration-coupling-bias-sign", "graspsim/glove/calibration.py",
      "b[i] -= k * self.offset[j]", "b[i] += k * self.offset[j]",
      ("tests/glove/test_glove_calibration.py",), "thumb cross-coupling offset added"),
    M("calibration-gain-abs", "graspsim/glove/calibration.py",
      "m = np.diag(self.gain.astype(float))", "m = np.diag(np.abs(self.gain.astype(float)))",
      ("tests/glove/test_glove_calibration.py",), "negative gains (inverted sensors) lost"),
    # -- mapping -----------------------------------------------------------------------------
    M("mapping-no-clip", "graspsim/mapping/joints.py",
      "return np.clip(values, lo, hi)", "return values",
      ("tests/mapping/test_joint_mapping.py",), "mapped targets leave the joint limits"),
    M("mapping-gain-ignored", "graspsim/mapping/joints.py",
      "matrix[rows[joint], col[human]] += gain * r.number(",
      "matrix[rows[joint], col[human]] += r.number(",
      ("tests/mapping/test_joint_mapping.py",), "a mapping entry's gain ignored"),
    # -- forward kinematics -------------------------------------------------------------------
    M("fk-rotation-order", "graspsim/hands/kinematics.py",
      "m = np.hstack([o, o @ k, o @ k @ k, origin[:3, 3:]])",
      "m = np.hstack([o, k @ o, k @ k @ o, origin[:3, 3:]])",
      ("tests/hands/test_hand_models.py",), "joint rotation applied in the parent frame"),
    M("fk-translation-in-child-frame", "graspsim/hands/kinematics.py",
      "pos[child] = pos[parent] + out[..., 9]",
      "pos[child] = pos[parent] + m[:, 3]",
      ("tests/hands/test_hand_models.py",), "a joint's origin offset not turned by its parent"),
    M("principal-axes-lapack-basis", "graspsim/model/geometry.py",
      "    axes = _canonical_degenerate_axes(moments, axes, scale)\n", "",
      ("tests/model/test_principal_axes.py",),
      "a plane of equal moments keeps whichever axes LAPACK returns (the URDF text varies)"),
    M("rpy-minus-pi", "graspsim/model/transforms.py",
      "return float(np.pi) if angle <= -np.pi + 1e-9 else angle", "return angle",
      ("tests/model/test_principal_axes.py",), "a half turn written as -pi or +pi (sign of a 0)"),
    # -- segmentation ------------------------------------------------------------------------
    M("segmentation-hold-needs-no-motion", "graspsim/classify/segmentation.py",
      "if self._rms(smooth - self.rest_ref) > self.min_displacement:",
      "if self._rms(smooth - self.rest_ref) >= 0.0:",
      ("tests/classify/test_classify_segmentation.py",),
      "any quiet spell counts as a hold, even at rest"),
    M("steady-window-noisiest", "graspsim/classify/segmentation.py",
      "start = int(np.argmin(cost))", "start = int(np.argmax(cost))",
      ("tests/classify/test_unsegmented.py",),
      "the steady segmentation takes the busiest window, not the steadiest"),
    M("peak-rest-sparsest-cluster", "graspsim/classify/segmentation.py",
      "best = int(np.argmin(radius))", "best = int(np.argmax(radius))",
      ("tests/classify/test_peak_segmentation.py",),
      "the subject's rest is taken from the sparsest postures (a hold), not the densest"),
    M("peak-own-rest-never-used", "graspsim/classify/segmentation.py",
      "_rms_rows(own - ref) < OWN_REST_RATIO * _rms_rows(own - hold)",
      "_rms_rows(own - ref) > OWN_REST_RATIO * _rms_rows(own - hold)",
      ("tests/classify/test_peak_segmentation.py",),
      "a file's own rest is refused when it is near the subject's rest (drift not cancelled)"),
    M("peak-busiest-window", "graspsim/classify/segmentation.py",
      "a = int(np.argmin(cost))", "a = int(np.argmax(cost))",
      ("tests/classify/test_peak_segmentation.py",),
      "the peak hold takes the busiest displaced window, not the steadiest"),
    M("peak-subject-rest-not-subtracted", "graspsim/classify/features.py",
      "x = x - np.asarray(segment.rest_posture, dtype=np.float64)", "x = x",
      ("tests/classify/test_peak_segmentation.py",),
      "a file without its own rest keeps its absolute posture"),
    M("thirdparty-crosstalk-one-side", "graspsim/glove/thirdparty.py",
      "for n in (j - 1, j + 1):", "for n in (j - 1,):",
      ("tests/glove/test_thirdparty_effects.py",),
      "the generator's cross-talk reaches one neighbour only"),
    M("repair-no-seam-merge", "graspsim/scene/repair.py",
      "merged.merge_vertices(merge_tex=True, merge_norm=True)",
      "merged.remove_unreferenced_vertices()",
      ("tests/scene/test_mesh_repair.py",), "texture seams are left open"),
    # -- classifiers -------------------------------------------------------------------------
    M("gmm-priors-ignored", "graspsim/classify/gmm.py",
      "return self.class_log_likelihood(X) + self.class_log_prior_",
      "return self.class_log_likelihood(X)",
      ("tests/classify/test_classify_gmm.py",), "class priors left out of the posterior"),
    M("gmm-scorer-priors-ignored", "graspsim/classify/gmm.py",
      "const = (np.log(gm.weights_[k]) + self.class_log_prior_[c] + log_det",
      "const = (np.log(gm.weights_[k]) + log_det",
      ("tests/classify/test_classify_gmm.py",), "the streaming scorer drops the priors"),
    M("mlp-score-one-no-relu", "graspsim/classify/mlp.py",
      "h = np.maximum(h @ w + b, 0.0)", "h = h @ w + b",
      ("tests/classify/test_classify_mlp.py",), "the numpy streaming path forgets the ReLU"),
    M("mlp-unstandardised", "graspsim/classify/mlp.py",
      "Z = (X - self.scaler_mean_) / self.scaler_scale_\n        with torch.no_grad():",
      "Z = X - self.scaler_mean_\n        with torch.no_grad():",
      ("tests/classify/test_classify_mlp.py", "tests/classify/test_classify_loso.py"),
      "predictions skip the feature scaling"),
    M("mlp-class-noise-one-class", "graspsim/classify/mlp.py",
      'eps = torch.einsum("nd,nde->ne", eps, factor[ytr])',
      'eps = torch.einsum("nd,nde->ne", eps, factor[torch.zeros_like(ytr)])',
      ("tests/classify/test_classify_mlp.py",),
      "every sample's input noise is shaped like the first class's spread"),
    M("mlp-class-noise-uncentred", "graspsim/classify/mlp.py",
      "zk = Z[y_idx == k] - Z[y_idx == k].mean(axis=0)", "zk = Z[y_idx == k]",
      ("tests/classify/test_classify_mlp.py",),
      "the class covariance of the input noise is taken about zero, not the class mean"),
    # -- model store -------------------------------------------------------------------------
    M("store-no-hash-check", "graspsim/classify/store.py",
      'if _sha256(fpath) != entry["sha256"]:', 'if not entry["sha256"]:',
      ("tests/classify/test_classify_store.py",), "a changed parameter file is loaded"),
    M("store-nan-accepted", "graspsim/classify/store.py",
      "if not np.all(np.isfinite(a)):", "if not np.any(np.isfinite(a)):",
      ("tests/classify/test_classify_store.py",), "arrays with NaN accepted"),
    # -- pipeline and results ----------------------------------------------------------------
    M("pipeline-weak-motors", "graspsim/pipeline/session.py",
      "config=TrialConfig(accel=self.config.accel), search=search,",
      "config=TrialConfig(accel=self.config.accel, effort_scale=0.02), search=search,",
      ("tests/pipeline/test_demo.py",), "every pipeline trial at 2 % motor effort"),
    M("pipeline-non-grasp-tried", "graspsim/pipeline/session.py",
      "if is_non_grasp(prediction.label):", "if False:",
      ("tests/pipeline/test_pipeline.py",), "a predicted rest class still runs a trial"),
    M("pipeline-threshold-inverted", "graspsim/pipeline/session.py",
      "chosen = prediction.label if p_best >= self.config.threshold else UNKNOWN",
      "chosen = prediction.label if p_best < self.config.threshold else UNKNOWN",
      ("tests/pipeline/test_demo.py",), "confident grasps become unknown"),
    M("results-reason-dropped", "graspsim/pipeline/report.py",
      '"reason": o.skipped if r is None else (r.reason or ""),',
      '"reason": o.skipped if r is None else "",',
      ("tests/pipeline/test_demo.py",), "results.csv loses the failure reason"),
    M("results-not-flushed", "graspsim/pipeline/report.py",
      "        self._writer.writerow(outcome_row(event.grasp, event.outcome))\n"
      "        self._fh.flush()",
      "        self._writer.writerow(outcome_row(event.grasp, event.outcome))\n",
      ("tests/pipeline/test_pipeline.py",), "results rows stay in a buffer until the end"),
    # -- the trial request door and planning in experiments (issue 20) ----------------------
    M("request-friction-not-applied", "graspsim/sim/request.py",
      "world.set_object_friction((lateral * self.friction_scale, spinning, rolling))",
      "world.set_object_friction((lateral, spinning, rolling))",
      ("tests/sim/test_request.py",), "a swept friction_scale never reaches the object"),
    M("request-friction-not-restored", "graspsim/sim/request.py",
      "        finally:\n            world.set_object_friction(obj.friction)",
      "        finally:\n            pass",
      ("tests/sim/test_request.py",), "the scaled friction stays for the next trial"),
    M("request-library-ignored", "graspsim/sim/request.py",
      '    if source in ("library", "library+search"):\n        if plan_path(',
      '    if source in ("library+search",):\n        if plan_path(',
      ("tests/sim/test_request.py",), "plan source library runs the rule plan"),
    M("request-plan-file-of-another-object", "graspsim/sim/request.py",
      "    if record.object != obj.name:", "    if False:",
      ("tests/sim/test_request.py",), "a plan made for another object is run"),
    M("request-replay-drops-parameters", "graspsim/sim/request.py",
      "        for name, value in self.values.items():", "        for name, value in ():",
      ("tests/sim/test_request.py",), "a row's replay command loses its --set values"),
    M("request-case-seed-from-trial-seed", "graspsim/sim/request.py",
      "else case_seed(hand.name, obj.name, request.grasp_type))",
      "else request.seed % (2 ** 31))",
      ("tests/sim/test_request.py",), "each trial seed searches its own plan"),
    M("parameters-upper-bound-unchecked", "graspsim/sim/parameters.py",
      "if not self.low <= number <= self.high:", "if not self.low <= number:",
      ("tests/sim/test_request.py", "tests/experiments/test_spec.py"),
      "hold_time 1e9 and accel 1e308 accepted"),
    M("planning-replans-stored-cases", "graspsim/experiments/planning.py",
      "        if book.path(hand, obj, key.grasp_type).exists():\n"
      "            continue\n", "",
      ("tests/experiments/test_planning.py",), "a resumed run plans finished cases again"),
    M("planning-library-plus-search-never-searches", "graspsim/sim/request.py",
      '        return "rule" if source == "library" else "search"',
      '        return "rule" if source == "library" else "rule"',
      ("tests/experiments/test_planning.py",), "library+search runs rules where no plan ships"),
    M("session-glove-postures-dropped", "graspsim/pipeline/session.py",
      "request = self.request(grasp_type, obj, preshape if glove else None,",
      "request = self.request(grasp_type, obj, None if glove else None,",
      ("tests/pipeline/test_glove_grasp.py",), "the refined grasp ignores the glove"),
    M("session-mapped-closing-ignored", "graspsim/pipeline/session.py",
      'closed = mapped if self.config.closing == "mapped" else None',
      "closed = None",
      ("tests/pipeline/test_glove_grasp.py",), "--closing mapped changes nothing"),
    # -- hands import (issue 27) -------------------------------------------------------------
    M("import-closing-sign", "graspsim/handimport/roles.py",
      "return 1.0 if j.upper >= -j.lower else -1.0", "return 1.0 if j.upper <= -j.lower else -1.0",
      IMPORT_INFERENCE, "a joint closes toward the smaller side of its range"),
    M("import-approach-flipped", "graspsim/handimport/roles.py",
      "approach = np.mean(closing[others], axis=0)", "approach = -np.mean(closing[others], axis=0)",
      IMPORT_INFERENCE, "the approach axis points away from the side the fingers close to"),
    M("import-tip-nearest", "graspsim/handimport/tree.py",
      "along = vertices @ direction", "along = -(vertices @ direction)",
      IMPORT_INFERENCE, "the tip is the collision point nearest the joint, not the farthest"),
    M("import-thumb-opposition", "graspsim/handimport/roles.py",
      "if agree[k] < OPPOSES:", "if agree[k] > OPPOSES:",
      IMPORT_INFERENCE, "an unnamed thumb is never found by opposition"),
    M("import-roll-abduction-swapped", "graspsim/handimport/roles.py",
      "elif abs(axis @ along) < ALONG:", "elif abs(axis @ along) > ALONG:",
      IMPORT_INFERENCE, "abduction and roll joints swap roles"),
    M("import-mimic-one-hop", "graspsim/handimport/tree.py",
      "while leader in by_name and by_name[leader].mimic is not None:",
      "while False:", IMPORT_INFERENCE, "a mimic of a mimic keeps its first leader"),
    M("import-two-parents", "graspsim/handimport/structure.py",
      'if ends["child"] in parent_of:', "if False:",
      ("tests/handimport/test_import_structure.py",), "a link with two parent joints passes"),
    M("import-overwrites", "graspsim/handimport/run.py",
      "if target.exists() and not force:", "if False:",
      ("tests/handimport/test_import_cli.py",), "hand.yaml replaced without --force"),
    M("import-primitives-ignored", "graspsim/handimport/meshes.py",
      'and tag == "collisions" and collision == "primitives":',
      'and tag == "collisions" and collision == "mesh":',
      ("tests/handimport/test_import_meshes.py",), "--collision primitives keeps the meshes"),
    M("import-rounds-past-limit", "graspsim/handimport/writer.py",
      "if math.radians(d) < j.lower:", "if False:",
      ("tests/handimport/test_import_cli.py",), "a posture at a joint limit is written past it"),
    # -- hands import: the inferred wrap offset (issue 27, second landing) --------------------
    M("import-offset-open-tips", "graspsim/handimport/offsets.py",
      "poses = kin.link_poses(spec.expand(closed))",
      "poses = kin.link_poses(spec.expand(preshape))",
      IMPORT_OFFSETS, "the offset is where the pre-shaped fingertips are, not the closed ones"),
    M("import-offset-no-thumb", "graspsim/handimport/offsets.py",
      "return tips[moving_fingers(spec, preshape, closed)]",
      "return tips[[k for k in moving_fingers(spec, preshape, closed) if k != 0]]",
      IMPORT_OFFSETS, "the thumb's closed tip is left out of the offset"),
    M("import-offset-all-fingers", "graspsim/handimport/offsets.py",
      "return tips[moving_fingers(spec, preshape, closed)]", "return tips",
      IMPORT_OFFSETS, "fingers that do not move count in the offset"),
    M("import-offset-kept-on-a-tie", "graspsim/handimport/refine.py",
      "kept = n > held", "kept = n >= held",
      IMPORT_OFFSETS, "the offset is kept when it holds no more often than the default rule"),
    M("import-offset-never-tried", "graspsim/handimport/refine.py",
      "if gtype in WRAP_TYPES:", "if False:",
      IMPORT_OFFSETS, "the inferred offset is never tried"),
    M("import-turns-drop-offset", "graspsim/handimport/refine.py",
      "variant = {**base, **turn}", "variant = dict(turn)",
      IMPORT_OFFSETS, "a flip or tilt kept on top of the offset loses the offset"),
    M("import-offset-not-written", "graspsim/handimport/writer.py",
      '[round(float(x), 4) + 0.0 for x in v] if k == "offset" else v',
      '[0.0 for x in v] if k == "offset" else v',
      ("tests/handimport/test_import_cli.py",), "the kept offset is written as zeros"),
    # -- hands import: a wrap posture chosen by planned trials where rule trials are blind ----
    M("import-choice-never-planned", "graspsim/handimport/choice.py",
      "if grasp_type not in WRAP_TYPES or not blind:", "if True:",
      IMPORT_CHOICE, "a wrap posture is chosen by rule trials even where they are blind"),
    M("import-choice-blind-any-zero", "graspsim/handimport/choice.py",
      "all(row[j] == 0 for row in held)", "any(row[j] == 0 for row in held)",
      IMPORT_CHOICE, "an object one candidate misses counts as blind"),
    M("import-choice-pool-no-first-guesses", "graspsim/handimport/choice.py",
      "for i in [*firsts, *by_rule]:", "for i in by_rule:",
      IMPORT_CHOICE, "the first guesses are planned only when their rule trials rank them"),
    M("import-choice-pool-unbounded", "graspsim/handimport/choice.py",
      "return pool[:size]", "return pool",
      IMPORT_CHOICE, "every candidate is planned (the budget ignored)"),
    M("import-choice-rule-first", "graspsim/handimport/choice.py",
      "key=lambda i: (scores[i], totals[i], -i)", "key=lambda i: (totals[i], scores[i], -i)",
      IMPORT_CHOICE, "the planned choice ranks by rule trials first"),
    M("import-refine-rule-choice", "graspsim/handimport/refine.py",
      "k = choice.index", "k = max(range(len(scores)), key=lambda i: (scores[i], -i))",
      IMPORT_CHOICE, "refine keeps the rule choice whatever choice.py says"),
    M("import-refine-no-other-wrap-guess", "graspsim/handimport/refine.py",
      "for t in others_wrap:", "for t in ():",
      IMPORT_CHOICE, "a wrap grasp never tries the other wrap type's first guess"),
    M("import-planned-own-type-only", "graspsim/handimport/refine.py",
      "postures = {**current, gtype: (p, c)}", "postures = {gtype: (p, c)}",
      IMPORT_CHOICE, "the planned trials' hand holds only the planned type's posture"),
)

# -- the second physics engine (issue 24; appended as one block) ---------------------------
ENGINE_TESTS = ("tests/sim/test_engines.py",)
FRICTION_LAW_TESTS = ("tests/sim/test_pinch_rig.py",)
MUTATIONS += (
    M("mujoco-no-velocity-limit", "graspsim/sim/mujoco_world.py",
      "d.qvel[self._rotor_v] = np.minimum(np.maximum(speed, -vmax), vmax)",
      "d.qvel[self._rotor_v] = speed",
      ENGINE_TESTS, "MuJoCo drives no longer cap a joint's speed at its velocity limit"),
    M("mujoco-palm-at-joint-rate", "graspsim/sim/mujoco_world.py",
      'np.full(3, float(cfg["palm_rate"]))', 'np.full(3, float(protocol()["motor_gain"]))',
      ENGINE_TESTS, "the palm follows its target at the joints' rate, not pybullet's 20 %/step"),
    M("mujoco-drive-caps-ignored", "graspsim/sim/mujoco_world.py",
      "self.model.tendon_frictionloss[self._drive_tendon[3:]] = np.maximum(f, 0.0)",
      "self.model.tendon_frictionloss[self._drive_tendon[3:]] = self._effort",
      ENGINE_TESTS, "MuJoCo joints press with their full effort whatever cap is asked for"),
    M("mujoco-palm-cap-ignored", "graspsim/sim/mujoco_world.py",
      "m.tendon_frictionloss[self._drive_tendon[:3]] = cap",
      "m.tendon_frictionloss[self._drive_tendon[:3]] = self.settings.palm_max_force",
      ENGINE_TESTS, "a palm force cap asked for is not applied in MuJoCo"),
    M("mujoco-contacts-default-soft", "graspsim/sim/mujoco_world.py",
      '                pair.solref = tuple(cfg["contact_solref"])\n', "",
      ENGINE_TESTS, "hand-object contacts fall back to MuJoCo's soft default (fingers sink)"),
    M("mujoco-followers-aim-at-zero", "graspsim/sim/mujoco_world.py",
      "self._drive_target[3:] = q", "self._drive_target[3:] = np.where("
      "[n in self.hand.couplings for n in self.joint_names], 0.0, q)",
      ENGINE_TESTS, "coupled followers no longer follow their leaders in MuJoCo"),
    M("mujoco-friction-not-combined", "graspsim/sim/mujoco_world.py",
      "mu, spin = mu_hand * lateral,", "mu, spin = max(mu_hand, lateral),",
      ENGINE_TESTS, "hand-object friction is the larger coefficient, not pybullet's product"),
    M("mujoco-pads-not-soft", "graspsim/sim/mujoco_world.py",
      'pad = s.hand_spinning_friction if name.startswith("pad__") else 0.0', "pad = 0.0",
      ENGINE_TESTS, "the finger pads lose their torsional (soft-finger) friction in MuJoCo"),
    M("mujoco-friction-creeps", "graspsim/sim/engine_protocol.yaml",
      "noslip_iterations: 10", "noslip_iterations: 0", FRICTION_LAW_TESTS,
      "MuJoCo's soft friction creeps under load: a twist slips at 0.37 of pybullet's limit"),
    M("mujoco-shared-friction-budget", "graspsim/sim/engine_protocol.yaml",
      "friction_law: cylinder", "friction_law: ellipsoid", FRICTION_LAW_TESTS,
      "MuJoCo's elliptic cone shares one budget between sliding and torsion (pybullet: apart)"),
    M("mujoco-cylinder-blind-to-torsion", "graspsim/sim/mujoco_world.py",
      "v = abs(torque)", "v = abs(f2)", FRICTION_LAW_TESTS,
      "the friction law reads a sliding row as the torsion it scales the cone for"),
    M("mujoco-friction-scale-not-restored", "graspsim/sim/mujoco_world.py",
      "            self._friction_law.restore(self.model, law)", "            pass",
      ENGINE_TESTS, "a restored MuJoCo state keeps the friction scales of the step before"),
    M("runner-ignores-engine", "graspsim/sim/request.py",
      "world = open_world(request.engine, self.settings)",
      'world = open_world("pybullet", self.settings)',
      ENGINE_TESTS, "every request runs in PyBullet whatever engine it names"),
    M("agreement-counts-success-only", "graspsim/experiments/agreement.py",
      "agree += va == vb", 'agree += bool(ra["success"]) == bool(rb["success"])',
      ("tests/experiments/test_engine_experiments.py",),
      "two failures for different reasons count as the same verdict"),
    M("experiment-one-engine", "graspsim/experiments/spec.py",
      "keys.append(TrialKey(hand, obj, grasp_type, seed, params, engine))",
      "keys.append(TrialKey(hand, obj, grasp_type, seed, params))",
      ("tests/experiments/test_engine_experiments.py",),
      "an experiment over two engines runs every key in PyBullet only"),
    # -- issue 23: the newer code, one realistic bug each ----------------------------------
    # experiment report
    M("report-failed-rows-counted", "graspsim/experiments/report.py",
      '    ran = frame[frame["status"] == "ok"]\n    return Rate(',
      '    ran = frame[frame["status"] != "not_supported"]\n    return Rate(',
      REPORT_TESTS, "failed rows (errors) counted as unsuccessful trials in the rates"),
    M("report-wilson-centre-uncorrected", "graspsim/experiments/report.py",
      "centre = (p + z * z / (2 * n)) / denom", "centre = p / denom",
      REPORT_TESTS, "the Wilson interval centred on the shrunk rate"),
    M("report-ranking-worst-first", "graspsim/experiments/report.py",
      "key=lambda hr: (-(hr[1].value if hr[1].n else -1), hr[0])",
      "key=lambda hr: ((hr[1].value if hr[1].n else -1), hr[0])",
      REPORT_TESTS, "hands ranked from the worst success rate"),
    M("report-overlap-inverted", "graspsim/experiments/report.py",
      "if ra.interval[0] <= rb.interval[1]:", "if ra.interval[0] > rb.interval[1]:",
      REPORT_TESTS, "separated intervals reported as overlapping and the reverse"),
    # results rows and the store
    M("store-mm-column-in-metres", "graspsim/experiments/store.py",
      '"lift_displacement_mm": result.lift_displacement * 1000.0,',
      '"lift_displacement_mm": result.lift_displacement,',
      STORE_TESTS, "lift_displacement_mm holds metres"),
    M("store-direction-mm-in-metres", "graspsim/experiments/store.py",
      "else d.displacement * 1000.0", "else d.displacement",
      STORE_TESTS, "the per-direction _displacement_mm columns hold metres"),
    M("store-epsilon-without-closure", "graspsim/experiments/store.py",
      '"epsilon": None if q is None or not q.force_closure else q.epsilon,',
      '"epsilon": None if q is None else q.epsilon,',
      STORE_TESTS, "an epsilon stored for grasps without force closure"),
    M("store-duplicate-keeps-failed", "graspsim/experiments/store.py",
      'found[i][3] != "failed", -i))', 'found[i][3] == "failed", -i))',
      STORE_TESTS, "of a key stored twice, the failed row is kept over the ok one"),
    M("store-lock-taken-from-live-writer", "graspsim/experiments/store.py",
      "if host == socket.gethostname() and pid > 0 and not _pid_alive(pid):",
      "if host == socket.gethostname() and pid > 0:",
      STORE_TESTS, "a running writer's lock taken over by a second run"),
    M("parts-foreign-rows-accepted", "graspsim/experiments/parts.py",
      "if found != experiment or rows != {experiment}:",
      "if found != experiment and rows != {experiment}:",
      STORE_TESTS, "a part whose rows carry another experiment's hash is read as ours"),
    M("inputs-plan-file-not-hashed", "graspsim/experiments/inputs.py",
      "files = tuple(sorted((p.name, file_digest(p)) for p in paths if p.is_file()))",
      'files = tuple(sorted((p.name, "") for p in paths if p.is_file()))',
      STORE_TESTS, "an edited plan file does not mark its stored trials changed"),
    M("inputs-subfolders-not-hashed", "graspsim/experiments/inputs.py",
      "        dirnames[:] = sorted(d for d in dirnames",
      "        dirnames[:] = [] and sorted(d for d in dirnames",
      STORE_TESTS, "files in a hand's or object's subfolders (meshes) not fingerprinted"),
    M("runner-failed-rows-not-retried", "graspsim/experiments/runner.py",
      'failed = {k for k, r in store.rows.items() if r.status == "failed" and k not in changed}',
      "failed = set()",
      STORE_TESTS, "failed rows of an earlier run are never retried"),
    M("planning-plans-every-seed", "graspsim/experiments/planning.py",
      "        if case in seen:\n            continue\n        seen.add(case)\n",
      "        seen.add(case)\n",
      ("tests/experiments/test_planning.py",), "a case is planned once per seed"),
    # signals and locks
    M("safety-deferred-lets-sigint-through", "graspsim/safety.py",
      "    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):",
      "    for sig in (signal.SIGTERM, signal.SIGHUP):",
      SAFETY_TESTS, "Ctrl-C while outputs close is not deferred"),
    M("safety-lock-shared", "graspsim/safety.py",
      "fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)",
      "fcntl.flock(fh.fileno(), fcntl.LOCK_SH | fcntl.LOCK_NB)",
      SAFETY_TESTS, "a second writer of the same output is not refused"),
    M("safety-second-signal-raised", "graspsim/safety.py",
      "        if _STOPPING:\n            return\n        _STOPPING.append(signal.Signals(signum)"
      ".name)\n        raise make(signum)",
      "        _STOPPING.append(signal.Signals(signum).name)\n        raise make(signum)",
      SAFETY_TESTS, "a second SIGTERM interrupts the clean-up the first started"),
    M("safety-fresh-empty-lock-removed", "graspsim/safety.py",
      "    if time.time() - info.st_mtime < min_age:\n        return False",
      "    if time.time() - info.st_mtime < 0:\n        return False",
      SAFETY_TESTS, "an empty lock a writer is filling right now is removed"),
    # glove recording readers
    M("reader-range-check-first-block-only", "graspsim/glove/frames.py",
      "        if self.check is not None:\n",
      "        if self.check is not None and self.n == 0:\n",
      READER_TESTS, "the raw-range check applied to the first block of rows only"),
    M("reader-range-check-upper-only", "graspsim/glove/layouts.py",
      "bad = (values < lo) | (values > hi)", "bad = values > hi",
      READER_TESTS, "raw values below the range accepted"),
    M("reader-range-line-is-row-in-block", "graspsim/glove/recording_io.py",
      'f"{path}:{lines[r]}", channels[c]', 'f"{path}:{r + 1}", channels[c]',
      READER_TESTS, "an out-of-range value refused at the wrong line"),
    M("loading-calibration-beside-only", "graspsim/glove/loading.py",
      "for folder in (p.parent, p.parent.parent, p.parent.parent.parent):",
      "for folder in (p.parent,):",
      LOADING_TESTS, "a subject's calibration above its session folders is not found"),
    M("loading-found-calibration-beats-given", "graspsim/glove/loading.py",
      "cal_path = Path(calibration_path) if calibration_path else find_calibration(p)",
      "cal_path = find_calibration(p) or (Path(calibration_path) if calibration_path else None)",
      LOADING_TESTS, "--calibration ignored when a calibration lies beside the recording"),
    M("loading-degrees-read-as-radians", "graspsim/estimate/angle_filter.py",
      'rec.values if rec.units == "rad" else np.deg2rad(rec.values))',
      "rec.values)",
      ("tests/estimate/test_angle_filter.py",), "a calibration recording in degrees fitted as rad"),
    # stretch-glove protocol
    M("stretch-block-crc-unchecked", "graspsim/glove/stretch_protocol.py",
      "        ok &= _crc8_rows(block[:, 2:-1]) == block[:, -1]\n", "",
      STRETCH_TESTS, "frames parsed in blocks are not CRC-checked"),
    M("stretch-seq-gap-no-wrap", "graspsim/glove/stretch_protocol.py",
      "self.seq_gaps += int(((np.diff(s) - 1) % 256).sum())",
      "self.seq_gaps += int((np.diff(s) - 1).sum())",
      STRETCH_TESTS, "lost frames counted without the 8-bit sequence wrap"),
    M("stretch-counts-big-endian", "graspsim/glove/stretch_protocol.py",
      '.view("<u2")', '.view(">u2")',
      STRETCH_TESTS, "the 16-bit counts decoded big-endian"),
    # estimators
    M("kalman-filter-gain-sign", "graspsim/estimate/kalman.py",
      "self._F = model.A - model.K @ model.H @ model.A",
      "self._F = model.A + model.K @ model.H @ model.A",
      ESTIMATE_TESTS, "the correction added with the wrong sign"),
    M("angle-filter-starts-at-zero", "graspsim/estimate/angle_filter.py",
      "            kf.x[:] = np.tile(angles, model.lags)\n", "            kf.x[:] = 0.0\n",
      ESTIMATE_TESTS, "the filter starts from zero angles, not the first reading"),
    M("refine-intercept-dropped", "graspsim/estimate/refine.py",
      "x = x + K @ (y - lik.m0_ - M @ x)", "x = x + K @ (y - M @ x)",
      ESTIMATE_TESTS, "bone refinement forgets the signal model's intercept"),
    M("refine-covariance-never-shrinks", "graspsim/estimate/refine.py",
      "            P = (I - K @ M) @ P\n", "",
      ESTIMATE_TESTS, "the refinement's uncertainty never shrinks"),
    M("personal-gain-not-applied", "graspsim/estimate/personal.py",
      "            y = y / gain\n", "",
      PERSONAL_TESTS, "the personal observation forgets the wearer's gain"),
    M("personal-gain-slope-sign", "graspsim/estimate/personal.py",
      "np.clip(self.gain_a_ + self.gain_b_ * rho, *GAIN_RANGE)",
      "np.clip(self.gain_a_ - self.gain_b_ * rho, *GAIN_RANGE)",
      PERSONAL_TESTS, "a trace that moved more is given a smaller gain"),
    M("refine-weight-ignored", "graspsim/estimate/personal.py",
      "refined = x0 + self.refine_weight_ * (traj[-1] - x0)", "refined = traj[-1]",
      ESTIMATE_TESTS, "personalise takes the whole refinement step, not the fitted share"),
    M("refine-weight-wrong-target", "graspsim/estimate/personal.py",
      "wanted.append(Y[j] - loo[j])", "wanted.append(loo[j] - Y[j])",
      ESTIMATE_TESTS, "the step weight is fitted towards the initial guess, not the truth"),
    M("refine-weight-not-held-out", "graspsim/estimate/personal.py",
      "lik = SignalLikelihood().fit(Y[keep], [signals[k] for k in keep])",
      "lik = SignalLikelihood().fit(Y, signals)",
      ESTIMATE_TESTS, "the step weight is fitted on subjects the likelihood has seen"),
    M("subject-gain-range-unchecked", "graspsim/estimate/personal.py",
      '_channel_values(path, data, "gain", *GAIN_RANGE, "a per-trace gain")',
      '_channel_values(path, data, "gain", 0.0, 1e9, "a per-trace gain")',
      PERSONAL_TESTS, "a subject file's gain of 2 is taken as a hand"),
    M("subject-old-format-claims-personal", "graspsim/estimate/personal.py",
      "        if fmt == SUBJECT_FORMATS[0]:\n",
      "        if fmt == 'never':\n",
      PERSONAL_TESTS, "a format-1 subject file may claim a personal observation"),
    M("stream-personal-gain-dropped", "graspsim/estimate/stretch_stream.py",
      'p["hand_length_mm"], p["gain"])[0]', 'p["hand_length_mm"], np.ones(9))[0]',
      PERSONAL_TESTS, "the live stream forgets the wearer's gain"),
    M("kalman-centred-intercept-ignored", "graspsim/estimate/kalman.py",
      "self.x = self._F @ self.x + self._K @ (y - self._y0)",
      "self.x = self._F @ self.x + self._K @ y",
      PERSONAL_TESTS, "a centred Kalman model sees signals without their mean removed"),
    # PMD projection
    M("pmd-box-clip-one-side", "graspsim/pmd/teleop.py",
      "return np.clip(q, self._proj.lo, self._proj.hi) if self.box else q",
      "return np.minimum(q, self._proj.hi) if self.box else q",
      ("tests/pmd/test_pmd_teleop.py",), "PMD coordinates clipped only at the top of the box"),
    M("pmd-joint-limits-not-clipped", "graspsim/pmd/teleop.py",
      "        h = self.basis.origin + q @ self._proj.rows\n"
      "        return np.clip(h, self._lo, self._hi)",
      "        h = self.basis.origin + q @ self._proj.rows\n        return h",
      ("tests/pmd/test_pmd_teleop.py",), "projected postures leave the joint limits"),
    M("pmd-group-box-weakest-group", "graspsim/pmd/fit.py",
      "        ks[m - 1] = max(float(np.quantile(", "        ks[m - 1] = min(float(np.quantile(",
      ("tests/pmd/test_pmd_fit.py",), "the per-group box holds the coverage of one group only"),
    M("pmd-group-box-rule-ignored", "graspsim/pmd/fit.py",
      "samples.groups[keep] if box == \"groups\" else None)",
      "None)",
      ("tests/pmd/test_pmd_fit.py",), "fit --box groups sizes the box on the pooled data"),
    # plans, symmetry, search
    M("plan-file-of-another-hand", "graspsim/sim/plan_file.py",
      "        if record.hand != hand.name:", "        if False:",
      PLAN_TESTS, "a plan file written for another hand is loaded"),
    M("plan-file-upper-limit-unchecked", "graspsim/sim/plan_file.py",
      "if not joint.lower - LIMIT_SLACK <= value <= joint.upper + LIMIT_SLACK:",
      "if not joint.lower - LIMIT_SLACK <= value:",
      PLAN_TESTS, "a plan's joint value above the joint's limit accepted"),
    M("request-plan-of-another-grasp-type", "graspsim/sim/request.py",
      "    if record.grasp_type != grasp_type:", "    if False:",
      ("tests/sim/test_request.py",), "a plan file of another grasp type is run"),
    M("symmetry-crossed-parts-symmetric", "graspsim/sim/symmetry.py",
      "if any(abs(abs(a @ axis) - 1.0) > tol for a in axes):",
      "if any(abs(a @ axis) - 1.0 > tol for a in axes):",
      ("tests/sim/test_symmetry.py",), "round parts on crossed axes taken as one symmetric body"),
    M("symmetry-off-axis-parts", "graspsim/sim/symmetry.py",
      "if np.abs(off_axis).max() > tol:", "if False:",
      ("tests/sim/test_symmetry.py",), "parallel round parts side by side taken as symmetric"),
    M("search-elite-worst", "graspsim/sim/search.py",
      "s.update(scorer.settle_top(s.everything, n_elite)[:n_elite])",
      "s.update(scorer.settle_top(s.everything, n_elite)[-n_elite:])",
      SEARCH_TESTS, "the cross-entropy step keeps the worst candidates as its elite"),
    M("search-side-by-side-misaligned", "graspsim/sim/search.py",
      "search.everything.extend(out[at:at + len(xs)])",
      "search.everything.extend(out[:len(xs)])",
      SEARCH_TESTS, "searches run side by side take each other's candidates"),
    M("closure-batched-pads-with-zeros", "graspsim/sim/closure.py",
      "np.repeat(s[-1:], rows - len(s), axis=0)", "np.zeros((rows - len(s), 6))",
      ("tests/sim/test_closure.py",), "a short wrench set padded with zero wrenches in a batch"),
    M("closure-batched-one-level", "graspsim/sim/closure.py",
      "            active[idx[~better]] = False\n        step *= 0.5\n",
      "            active[:] = False\n        step *= 0.5\n",
      ("tests/sim/test_closure.py",), "the batched refinement stops after one probe per level"),
    M("closure-separation-far-side", "graspsim/sim/closure.py",
      "h = np.where(ok, -g[rows, s] / np.maximum(norm, 1e-300), np.inf)",
      "h = np.where(ok, g[rows, s] / np.maximum(norm, 1e-300), np.inf)",
      ("tests/sim/test_closure.py",),
      "the separation bound reads the wrench nearest along -x, not the farthest"),
    M("closure-separation-frozen", "graspsim/sim/closure.py",
      "        x = x + gamma[:, None] * d\n", "        x = x + 0.0 * gamma[:, None] * d\n",
      ("tests/sim/test_closure.py",), "the Frank-Wolfe iterate never leaves its start"),
    M("stage1-separation-other-sets", "graspsim/sim/stage1.py",
      "* width] for g in keep]", "* width] for g in keep[::-1]]",
      SEARCH_TESTS, "each candidate's bound and hull from another candidate's contacts"),
    M("distance-hull-edges-of-the-next-face", "graspsim/scene/distance.py",
      "        k, f = np.nonzero(visible & ~inside[:, None])\n",
      "        k, f = np.nonzero(visible & ~inside[:, None])\n"
      "        f = (f + 1) % len(self.normals)\n",
      ("tests/scene/test_distance.py",),
      "a hull's exact distance beyond an edge measured to the edges of the wrong faces"),
    M("kinematics-sine-sign", "graspsim/hands/kinematics.py",
      "out[..., 0:3] + s * out[..., 3:6]", "out[..., 0:3] - s * out[..., 3:6]",
      ("tests/hands/test_hand_models.py",), "every joint turns the wrong way"),
    M("stage1-closed-hand-in-table", "graspsim/sim/stage1.py",
      "            if table[j] < 0:\n", "            if table[j] < -1.0:\n",
      SEARCH_TESTS, "a hand that closes into the table is scored"),
    # -- closing in a posture space (issue 25: GraspIt's eigengrasp way) ----------------------
    M("closing-hand-half-steps", "graspsim/sim/stage1.py",
      "return self.space.clip(self.q_pre0 + a), None",
      "return self.space.clip(self.q_pre0 + 0.5 * a), None",
      ("tests/sim/test_search.py",), "closing hand moves the searched pre-shape by half steps"),
    M("closing-hand-to-the-rule-closed", "graspsim/sim/stage1.py",
      "return pre, np.clip(pre + self.closing_motion, self._lo, self._hi)",
      "return pre, np.clip(self.closed0, self._lo, self._hi)",
      ("tests/sim/test_search.py",), "closing hand closes to the rule's closed posture, not "
      "along the grasp type's motion from the searched pre-shape"),
    M("closing-motion-reversed", "graspsim/sim/stage1.py",
      "self.closing_motion = self.closed0 - self.pre0",
      "self.closing_motion = self.pre0 - self.closed0",
      ("tests/sim/test_search.py",), "the fingers open instead of closing"),
    M("synergy-basis-not-the-motors", "graspsim/sim/stage1.py",
      "    if syn is not None:\n        k = min(m, len(syn.names))",
      "    if syn is None:\n        k = min(m, len(syn.names))",
      ("tests/sim/test_search.py",), "a synergy hand searches the PCA of its designed "
      "postures instead of its motors"),
    M("synergy-basis-step-whole-range", "graspsim/sim/stage1.py",
      "((syn.upper - syn.lower)[:k, None] / 4.0)", "((syn.upper - syn.lower)[:k, None])",
      ("tests/sim/test_search.py",), "a synergy hand's search step is the motor's whole range"),
    M("space-origin-grasp-turns-the-space", "graspsim/sim/stage1.py",
      "off = self.pre0 - (space.origin + space.coordinates(self.pre0) @ space.directions)",
      "off = self.pre0 - space.origin",
      ("tests/sim/test_search.py",), "space_origin grasp moves the origin by the whole "
      "pre-shape, not its part off the space"),
    M("closing-modes-swapped", "graspsim/sim/stage1.py",
      'if self.cfg.closing == "hand":', 'if self.cfg.closing == "space":',
      ("tests/sim/test_search.py",), "closing hand and space swapped"),
    # -- hand-design study (issue 26) --------------------------------------------------------
    M("design-penalty-rewards", "graspsim/design/evaluate.py",
      "    out.pruned = out.objects_run < len(objects)\n    out.score = out.tally.rate - cost",
      "    out.pruned = out.objects_run < len(objects)\n    out.score = out.tally.rate + cost",
      DESIGN_TESTS, "a design's size penalty adds to its score"),
    M("design-self-collision-ignored", "graspsim/design/constraints.py",
      "        if pairs:\n", "        if not pairs:\n",
      DESIGN_TESTS, "a design whose fingers collide at the open pose is accepted"),
    M("design-ranked-worst-first", "graspsim/design/run.py",
      'return sorted(full, key=lambda r: -r["score"])',
      'return sorted(full, key=lambda r: r["score"])',
      DESIGN_TESTS, "the best designs are the worst ones"),
    M("design-pareto-self-beaten", "graspsim/design/report.py",
      "(s2 >= s and d2 <= d) and (s2 > s or d2 < d)", "(s2 >= s and d2 <= d)",
      DESIGN_TESTS, "a design beats itself on the Pareto front (the front is empty)"),
    M("design-sampler-seed-ignores-k", "graspsim/design/study.py",
      "SeedSequence([seed, k])", "SeedSequence([seed, 0])",
      DESIGN_TESTS, "every design of a study is proposed from the same sampler seed"),
    M("design-draws-same-by-name", "graspsim/design/draws.py",
      "    return obj.kind, tuple(sorted(", "    return obj.name, tuple(sorted(",
      DRAW_TESTS, "a training object is never the held-out one it copies (names differ)"),
    M("design-shared-draws-accepted", "graspsim/design/spec.py",
      "    _disjoint(source, spec)\n    return spec\n", "    return spec\n",
      DRAW_TESTS, "a spec whose training draw holds held-out objects is accepted"),
    M("design-training-draw-dropped", "graspsim/design/objectsets.py",
      'return (*spec.objects, *_generated(spec, spec.training_household, root, "training"))',
      "return spec.objects",
      DRAW_TESTS, "designs are trained on the named objects only, not the generated draw"),
    M("design-training-draw-as-heldout", "graspsim/design/objectsets.py",
      '_generated(spec, spec.training_household, root, "training")',
      '_generated(spec, spec.training_household, root, "heldout")',
      DRAW_TESTS, "the training draw is written (and named) as held-out objects"),
    M("design-training-draw-not-hashed", "graspsim/design/spec.py",
      'data["training_household"] = self.training_household',
      'data["training_household"] = None',
      DRAW_TESTS, "a study of one training draw resumes as a study of another"),
)


def copy_project(dest: Path) -> None:
    """Copy what the tests need into ``dest``."""
    for name in COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns(
                "__pycache__", ".pytest_cache", ".hypothesis"))
        else:
            shutil.copy2(src, dest / name)


def run_one(m: Mutation, work: Path, python: str) -> tuple[str, float, str]:
    """Apply ``m`` in ``work``, run its tests, restore; returns (verdict, seconds, detail)."""
    target = work / m.path
    original = target.read_text()
    count = original.count(m.old)
    if count != 1:
        return "stale", 0.0, f"expected the old text once in {m.path}, found it {count} times"
    target.write_text(original.replace(m.old, m.new))
    start = time.perf_counter()
    try:
        proc = subprocess.run(
            [python, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "--timeout", "120",
             *m.tests], cwd=work, capture_output=True, text=True, timeout=RUN_TIMEOUT)
        seconds = time.perf_counter() - start
        last = (proc.stdout.strip().splitlines() or [""])[-1]
        failed = [ln.split(" - ")[0].removeprefix("FAILED ") for ln in proc.stdout.splitlines()
                  if ln.startswith(("FAILED", "ERROR"))]
        if proc.returncode == 0:
            return "survived", seconds, last
        if proc.returncode in (1, 2) and (failed or "Timeout" in proc.stdout):
            return "caught", seconds, (failed[0] if failed else "timeout")
        return "caught", seconds, f"pytest exit {proc.returncode}: {last}"
    except subprocess.TimeoutExpired:
        return "caught", time.perf_counter() - start, f"hung past {RUN_TIMEOUT} s"
    finally:
        target.write_text(original)


def main(argv: list[str] | None = None) -> int:
    """Run the mutation check and print its table and JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-k", default="", help="only mutations whose id contains this")
    parser.add_argument("--list", action="store_true", help="print the mutations and stop")
    args = parser.parse_args(argv)
    chosen = [m for m in MUTATIONS if args.k in m.id]
    if args.list:
        for m in chosen:
            print(f"{m.id:36} {m.path:34} {m.what}")
        return 0
    python = sys.executable
    rows, survived, stale = [], [], []
    with tempfile.TemporaryDirectory(prefix="graspsim-mutate-") as tmp:
        work = Path(tmp)
        copy_project(work)
        for m in chosen:
            verdict, seconds, detail = run_one(m, work, python)
            rows.append((m, verdict, seconds, detail))
            print(f"{verdict:9} {seconds:6.1f}s  {m.id:36} {detail}", flush=True)
            if verdict == "survived":
                survived.append(m.id)
            elif verdict == "stale":
                stale.append(m.id)
    caught = sum(v == "caught" for _, v, _, _ in rows)
    print()
    print(f"{'mutation':36} {'module':34} {'verdict':9} caught by")
    for m, verdict, _, detail in rows:
        print(f"{m.id:36} {m.path:34} {verdict:9} {detail if verdict == 'caught' else ''}")
    print(json.dumps({"mutations": len(rows), "caught": caught, "survived": survived,
                      "stale": stale}))
    return 0 if caught == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
