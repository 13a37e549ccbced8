"""``graspsim classify train | eval | predict``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from graspsim.cli._inputs import add_range_arg
from graspsim.cli._numbers import nonnegative_int, positive_float, positive_int
from graspsim.cli._outputs import add_force_arg, claims_outputs
from graspsim.errors import GraspSimError, SpecError
from graspsim.model.text import json_text

MODEL_TYPES = ("gmm", "mlp")


def make_estimator(model_type: str, seed: int, params: dict | None = None):
    """A fresh GMM or MLP estimator with optional hyperparameters."""
    params = dict(params or {})
    params["random_state"] = seed
    if model_type == "gmm":
        from graspsim.classify.gmm import GMMGraspClassifier

        return GMMGraspClassifier(**params)
    if model_type == "mlp":
        from graspsim.classify.mlp import MLPGraspClassifier, torch_module

        torch_module()  # one line naming the mlp extra when torch is missing
        return MLPGraspClassifier(**params)
    raise GraspSimError(f"unknown model type {model_type!r} (known: gmm, mlp)")


def _min_per_class(model_type: str) -> int:
    """Samples a class needs in a training set: a GMM fits a covariance (2), an MLP 1."""
    return 2 if model_type == "gmm" else 1


def _add_data_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--data", nargs="+", required=True, metavar="PATH",
                   help="recording files or folders (searched recursively)")
    p.add_argument("--column-map", metavar="MAP", help="column-map YAML for third-party text files")
    p.add_argument("--labels", metavar="FILE", help="sidecar CSV of 'file,label' rows")
    p.add_argument("--features", metavar="JSON", help="feature spec JSON (default: 15 finger "
                   "sensors at the hold key frame minus rest, calibrated when possible)")
    _add_unsegmented_arg(p)
    add_range_arg(p)


def _add_unsegmented_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--on-unsegmented", choices=("error", "skip", "steady"), default="error",
                   help="a file where no rest -> motion -> hold is found (a still hand, a file "
                   "that starts mid-grasp): stop with an error (default), skip it, or use its "
                   "steadiest window (needs reference: absolute); each such file is reported")


def _report_segmentation(notes, to_json: bool = False) -> dict:
    """Print what segmentation did per unusual file and the counts on stderr (with --json
    too: stdout stays JSON only); return the same as a JSON summary."""
    from graspsim.classify.dataset import segmentation_counts

    counts = segmentation_counts(notes)
    unusual = [n for n in notes if n.action in ("steady", "skipped")]
    for n in unusual:
        print(f"{n.action}: {n.source}: {n.detail}", file=sys.stderr)
    if unusual or len(counts) > 1:
        print("segmentation: " + ", ".join(f"{v} {k}" for k, v in counts.items())
              + f" of {len(notes)} file(s)", file=sys.stderr)
    return {"counts": counts,
            "files": [{"file": n.source, "action": n.action, "detail": n.detail}
                      for n in unusual]}


def _spec_from(args):
    from graspsim.classify.features import FeatureSpec

    if not getattr(args, "features", None):
        return FeatureSpec()
    path = Path(args.features)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise SpecError(path, None, f"cannot read feature spec JSON ({exc})") from None
    return FeatureSpec.from_dict(data, source=str(path))


def _hyper(args) -> dict:
    out = {}
    if getattr(args, "n_components", None):
        nc = args.n_components
        out["n_components"] = nc if nc == "bic" else int(nc)
    for name in ("covariance_type", "reg_covar"):
        if getattr(args, name, None) is not None:
            out[name] = getattr(args, name)
    return out


def _load(args, spec):
    from graspsim.classify.dataset import load_dataset

    return load_dataset(args.data, spec, column_map=args.column_map, labels_file=args.labels,
                        on_unsegmented=args.on_unsegmented,
                        allow_out_of_range=args.allow_out_of_range)


def _layout_of(paths, column_map, allow_out_of_range: bool = False) -> str:
    from graspsim.classify.dataset import list_recordings, read_recording

    first = list_recordings(paths)[0][0]
    return read_recording(first, column_map=column_map,
                          allow_out_of_range=allow_out_of_range).layout


def cmd_train(args) -> int:
    """``graspsim classify train``: fit a classifier on recordings and save it (refuses a
    folder that already holds one unless --force; one writer at a time)."""
    from graspsim.safety import claim_output

    with claim_output(args.output, force=args.force, folder=True,
                      outputs=("manifest.json", "params.npz", "mlp.pt")):
        return _train(args)


def _train(args) -> int:
    from graspsim.classify.dataset import with_thresholds
    from graspsim.classify.evaluate import evaluate, splits_for
    from graspsim.classify.store import save_model

    if args.model == "mlp":
        from graspsim.classify.mlp import torch_module

        torch_module()  # before reading the data: one line naming the mlp extra
    spec = _spec_from(args)
    data = _load(args, spec)
    seg_report = _report_segmentation(data.notes, args.json)
    spec = with_thresholds(data.spec, data)
    hyper = _hyper(args)
    from graspsim.classify.evaluate import check_class_counts

    check_class_counts(data.y, _min_per_class(args.model))
    model = make_estimator(args.model, args.seed, hyper).fit(data.X, data.y)
    metrics = {"train_accuracy": float(np.mean(model.predict(data.X) == data.y))}
    protocol = args.cv
    if protocol == "auto":
        protocol = "loso" if len(set(data.groups)) > 1 else "kfold"
    if protocol != "none":
        rng = np.random.default_rng(args.seed)
        splits = splits_for(protocol, data.y, data.groups, rng, folds=5)
        res = evaluate(lambda i: make_estimator(args.model, args.seed + i, hyper),
                       data.X, data.y, splits, protocol, _min_per_class(args.model))
        metrics["cv"] = {"protocol": protocol, "seed": args.seed, **res.to_json()}
    out = save_model(args.output, model, spec, data.summary(), metrics,
                     layout=_layout_of(args.data, args.column_map, args.allow_out_of_range),
                     name=args.name)
    summary = {"model": str(out), "model_type": args.model, "classes": list(model.classes_),
               "n_samples": int(len(data.y)), **{k: v for k, v in metrics.items() if k != "cv"}}
    if "cv" in metrics:
        summary["cv_accuracy"] = metrics["cv"]["accuracy"]
        summary["cv_protocol"] = metrics["cv"]["protocol"]
    summary["segmentation"] = seg_report
    if args.json:
        print(json_text(summary))
    else:
        print(f"trained {args.model} on {summary['n_samples']} grasps of "
              f"{len(model.classes_)} classes -> {out}")
        print(f"training accuracy {100 * metrics['train_accuracy']:.1f} %"
              + (f"; {protocol} accuracy {100 * summary['cv_accuracy']:.1f} %"
                 if "cv" in metrics else ""))
        print(f"wrote {out}")
    return 0


@claims_outputs("plot")
def cmd_eval(args) -> int:
    """``graspsim classify eval``: cross-validate (or test) a classifier on recordings."""
    from graspsim.classify.evaluate import EvalResult, evaluate, plot_confusion, splits_for

    if args.model:
        from graspsim.classify.store import load_model

        stored = load_model(args.model)
        spec, model_type = stored.spec, stored.manifest["model_type"]
        hyper = {k: v for k, v in stored.classifier.get_params().items() if k != "random_state"}
    else:
        spec, model_type, hyper = _spec_from(args), args.model_type, _hyper(args)
    data = _load(args, spec)
    seg_report = _report_segmentation(data.notes, args.json)
    rng = np.random.default_rng(args.seed)
    if args.protocol == "none":
        if not args.model:
            raise GraspSimError("--protocol none (test a trained model as is) needs --model")
        classes = tuple(sorted(set(map(str, data.y)) | set(stored.classes)))
        index = {c: i for i, c in enumerate(classes)}
        cm = np.zeros((len(classes), len(classes)), dtype=int)
        pred = stored.classifier.predict(data.X)
        for t, p in zip(data.y, pred, strict=True):
            cm[index[str(t)], index[str(p)]] += 1
        res = EvalResult(classes, cm, [float(np.mean(pred == data.y))], "none")
    else:
        splits = splits_for(args.protocol, data.y, data.groups, rng, folds=args.folds,
                            repeats=args.repeats)
        res = evaluate(lambda i: make_estimator(model_type, args.seed + i, hyper),
                       data.X, data.y, splits, args.protocol, _min_per_class(model_type))
    if args.plot:
        plot_confusion(res, args.plot, f"{model_type} {args.protocol}: "
                       f"{100 * res.accuracy:.1f} %")
    if args.json:
        print(json_text({**res.to_json(), "segmentation": seg_report,
                          **({"wrote": [str(args.plot)]} if args.plot else {})}))
    else:
        print(f"{model_type} on {len(data.y)} grasps, {len(set(data.groups))} subject(s)")
        print(res.table())
        if args.plot:
            print(f"wrote {args.plot}")
    return 0


def cmd_predict(args) -> int:
    """``graspsim classify predict``: the grasp type(s) in one recording."""
    from graspsim.classify.dataset import read_recording, segment_one
    from graspsim.classify.features import feature_vector, recording_angles
    from graspsim.classify.online import OnlineGraspClassifier
    from graspsim.classify.store import load_model
    from graspsim.glove.calibration import Calibration
    from graspsim.glove.loading import find_calibration
    from graspsim.glove.rate import sample_rate

    stored = load_model(args.model)
    rec = read_recording(args.recording, column_map=args.column_map,
                         allow_out_of_range=args.allow_out_of_range)
    cal_path = find_calibration(args.recording) if stored.spec.calibrate else None
    cal = Calibration.load(cal_path) if cal_path is not None else None
    results = []
    if args.stream:
        online = OnlineGraspClassifier.from_model(stored, sample_rate(rec), rec.channels, cal,
                                                  rec.units)
        for t, v in zip(rec.times, rec.values, strict=True):
            pred = online.push(v, float(t))
            if pred is not None:
                results.append(pred)
    else:
        # converted in the recording's own buffer: a long file is held once
        values, units = recording_angles(rec, stored.spec, cal, in_place=True)
        seg, action, detail = segment_one(rec, values, units, stored.spec, args.on_unsegmented)
        if action in ("steady", "skipped"):
            print(f"{action}: {rec.source}: {detail}", file=sys.stderr)
        if seg is not None:
            x = feature_vector(values, seg, stored.spec)
            p = stored.classifier.predict_proba(x[None, :])[0]
            from graspsim.types import GraspPrediction

            classes = stored.classes
            results.append(GraspPrediction(classes[int(np.argmax(p))],
                                           {c: float(v) for c, v in zip(classes, p, strict=True)},
                                           float(rec.times[seg.key])))
    if args.json:
        print(json_text([{"label": r.label, "time": r.time, "probabilities": r.probabilities}
                          for r in results]))
    else:
        if not results:
            print("no grasp found", file=sys.stderr)
        for r in results:
            top = sorted(r.probabilities.items(), key=lambda kv: -kv[1])[:3]
            alts = ", ".join(f"{c} {p:.2f}" for c, p in top)
            print(f"t={r.time:.2f}s  {r.label}  ({alts})")
    return 0 if results else 1


def register(subparsers) -> None:
    """Add ``graspsim classify`` and its sub-commands."""
    p = subparsers.add_parser("classify", help="grasp-type recognition: train, evaluate, predict",
                              description="Train, evaluate and apply grasp-type classifiers "
                              "(per-class GMM of seed 002, or a torch MLP).")
    sub = p.add_subparsers(dest="classify_command", metavar="COMMAND")

    t = sub.add_parser("train", help="train a classifier on labelled recordings",
                       description="Labels come from a 'label' column, --labels FILE, or "
                       "folders DATA/<label>/*.txt (one grasp per file).")
    _add_data_args(t)
    t.add_argument("--model", choices=MODEL_TYPES, required=True,
                   help="classifier family: per-class GMM or the torch MLP (mlp extra)")
    t.add_argument("-o", "--output", required=True, metavar="DIR",
                   help="folder to write the model (manifest.json + parameters) into")
    t.add_argument("--force", action="store_true", help="replace a classifier already in DIR")
    t.add_argument("--seed", type=nonnegative_int, default=0,
                   help="seed of training and evaluation splits (default 0)")
    t.add_argument("--name", help="model name in the manifest (default: folder name)")
    t.add_argument("--cv", choices=("auto", "loso", "kfold", "none"), default="auto",
                   help="evaluation recorded in the manifest (auto: loso if several subjects)")
    _add_gmm_args(t)
    t.add_argument("--json", action="store_true", help="print JSON only")
    t.set_defaults(func=cmd_train)

    e = sub.add_parser("eval", help="evaluate a classifier under a protocol")
    who = e.add_mutually_exclusive_group(required=True)
    who.add_argument("--model", metavar="DIR", help="stored model: its features and settings")
    who.add_argument("--model-type", choices=MODEL_TYPES,
                     help="train a fresh classifier of this family in each split")
    _add_data_args(e)
    e.add_argument("--protocol", choices=("seed002", "loso", "kfold", "none"), required=True,
                   help="seed002: 20 train/10 test per class; loso: leave one subject out; "
                   "kfold: stratified; none: test a stored model as is")
    e.add_argument("--folds", type=positive_int, default=5,
                   help="kfold: number of folds (default 5)")
    e.add_argument("--repeats", type=positive_int, default=None,
                   help="seed002: random draws (default 10); kfold: repetitions (default 1)")
    e.add_argument("--seed", type=nonnegative_int, default=0,
                   help="seed of the splits and of training (default 0)")
    e.add_argument("--plot", metavar="PNG", help="write the confusion matrix as a PNG")
    add_force_arg(e, "an existing --plot file")
    _add_gmm_args(e)
    e.add_argument("--json", action="store_true", help="print JSON only")
    e.set_defaults(func=cmd_eval)

    r = sub.add_parser("predict", help="recognise the grasp in a recording")
    r.add_argument("--model", required=True, metavar="DIR",
                   help="stored classifier: a name in classifiers/ or a folder")
    r.add_argument("recording", help="recording to classify (graspsim CSV, .npz or text)")
    r.add_argument("--column-map", metavar="MAP",
                   help="column-map YAML for third-party text files")
    r.add_argument("--stream", action="store_true",
                   help="treat the file as a continuous stream (online, every grasp)")
    add_range_arg(r)
    _add_unsegmented_arg(r)
    r.add_argument("--json", action="store_true", help="print JSON only")
    r.set_defaults(func=cmd_predict)

    p.set_defaults(func=lambda _a: (p.print_help(), 2)[1])


def _add_gmm_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--n-components", metavar="N|bic", help="GMM components per class")
    p.add_argument("--covariance-type", choices=("full", "tied", "diag", "spherical"),
                   help="GMM covariance form (default: the model's, full)")
    p.add_argument("--reg-covar", type=positive_float,
                   help="GMM: value added to covariance diagonals (default: the model's)")
