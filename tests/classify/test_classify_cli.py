import json
from dataclasses import replace

import numpy as np
import pytest
from conftest import class_postures, make_recording

from graspsim.classify.dataset import load_dataset
from graspsim.cli import main
from graspsim.glove.recording_io import write_recording


@pytest.fixture(scope="module")
def folder_data(tmp_path_factory):
    """DATA/<label>/*.txt, one grasp per file, no label column, no metadata, no phases."""
    root = tmp_path_factory.mktemp("byfolder")
    rng = np.random.default_rng(3)
    postures = class_postures(rng, 4)
    for k, label in enumerate(("grip_a", "grip_b", "grip_c", "grip_d")):
        for t in range(6):
            rec = make_recording(rng, label, postures[k], "x", t, with_phases=False)
            rec = replace(rec, labels=None, meta={})
            write_recording(rec, root / label / f"trial{t}.txt")
    return root


def test_labels_from_folders_and_from_a_sidecar_file(folder_data, tmp_path):
    data = load_dataset([folder_data])
    assert sorted(set(data.y)) == ["grip_a", "grip_b", "grip_c", "grip_d"]
    sidecar = tmp_path / "labels.csv"
    rows = [f"{p},{'odd' if i % 2 else 'even'}" for i, p in enumerate(data.sources)]
    sidecar.write_text("file,label\n" + "\n".join(rows) + "\n")
    relabelled = load_dataset([folder_data], labels_file=sidecar)
    assert list(relabelled.y) == ["odd" if i % 2 else "even" for i in range(len(data.y))]
    np.testing.assert_allclose(relabelled.X, data.X)


def test_train_eval_predict_from_the_command_line(folder_data, tmp_path, capsys):
    out = tmp_path / "model"
    assert main(["classify", "train", "--data", str(folder_data), "--model", "gmm",
                 "-o", str(out), "--cv", "kfold", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["classes"] == ["grip_a", "grip_b", "grip_c", "grip_d"]
    assert summary["cv_accuracy"] > 0.9
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["metrics"]["cv"]["protocol"] == "kfold"
    assert main(["classify", "eval", "--model", str(out), "--data", str(folder_data),
                 "--protocol", "kfold", "--folds", "3", "--json",
                 "--plot", str(tmp_path / "cm.png")]) == 0
    res = json.loads(capsys.readouterr().out)
    assert set(res) == {"accuracy", "per_class", "confusion", "segmentation", "wrote"}
    assert res["wrote"] == [str(tmp_path / "cm.png")]  # output files are named in the JSON
    assert res["accuracy"] > 0.9 and (tmp_path / "cm.png").stat().st_size > 1000
    assert np.sum(res["confusion"]["matrix"]) == 24
    one = folder_data / "grip_c" / "trial2.txt"
    assert main(["classify", "predict", "--model", str(out), str(one), "--json"]) == 0
    pred = json.loads(capsys.readouterr().out)
    assert pred[0]["label"] == "grip_c"


def test_user_mistakes_exit_2_with_one_line(tmp_path, capsys, folder_data):
    assert main(["classify", "predict", "--model", str(tmp_path / "nope"), "x.csv"]) == 2
    assert main(["classify", "eval", "--model-type", "gmm", "--data", str(folder_data),
                 "--protocol", "loso"]) == 2
    err = capsys.readouterr().err
    assert "subjects" in err and "Traceback" not in err


def test_unlabelled_file_is_refused_with_its_name(tmp_path, capsys):
    rng = np.random.default_rng(0)
    rec = replace(make_recording(rng, "a", class_postures(rng)[0], "s", 0), labels=None, meta={})
    write_recording(rec, tmp_path / "lonely.csv")
    assert main(["classify", "train", "--data", str(tmp_path), "--model", "gmm",
                 "-o", str(tmp_path / "m")]) == 2
    assert "lonely.csv" in capsys.readouterr().err


def test_third_party_text_files_through_a_column_map(tmp_path, capsys):
    """Whitespace files, split date/time columns, CyberGlove-18 in degrees, a flag column,
    one grasp per file in DATA/<label>/, no phase column (velocity segmentation)."""
    from datetime import datetime, timedelta

    from graspsim.types import CYBERGLOVE18_CHANNELS, CYBERGLOVE22_CHANNELS

    rng = np.random.default_rng(9)
    postures = class_postures(rng, 3)
    keep = [CYBERGLOVE22_CHANNELS.index(c) for c in CYBERGLOVE18_CHANNELS]
    t0 = datetime(2024, 5, 1, 9, 30)
    for k, label in enumerate(("pinch", "wrap", "hang")):
        for t in range(6):
            rec = make_recording(rng, label, postures[k], "x", t)
            lines = []
            for i, row in enumerate(np.rad2deg(rec.values[:, keep])):
                stamp = (t0 + timedelta(seconds=rec.times[i])).strftime("%Y-%m-%d %H:%M:%S.%f")
                lines.append(stamp + " " + " ".join(f"{v:.2f}" for v in row) + " 1")
            (tmp_path / "data" / label).mkdir(parents=True, exist_ok=True)
            (tmp_path / "data" / label / f"t{t}.txt").write_text("\n".join(lines) + "\n")
    cmap = tmp_path / "lab.columns.yaml"
    cmap.write_text(
        "delimiter: whitespace\nheader: false\n"
        "time: {columns: [0, 1], format: '%Y-%m-%d %H:%M:%S.%f'}\n"
        f"layout: cyberglove18\nchannels: {list(range(2, 20))}\nunits: deg\nignore: [20]\n")
    out = tmp_path / "m"
    assert main(["classify", "train", "--data", str(tmp_path / "data"), "--column-map",
                 str(cmap), "--model", "gmm", "-o", str(out), "--cv", "kfold", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["classes"] == ["hang", "pinch", "wrap"] and summary["cv_accuracy"] > 0.9
    assert json.loads((out / "manifest.json").read_text())["layout"] == "cyberglove18"
