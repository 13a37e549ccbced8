"""Generated hand.yaml mistakes through `graspsim hands check` / `hands build`: exit 2, one line
naming the file, no traceback, and no output file left behind half-written."""

from __future__ import annotations

import copy
import tempfile
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspsim.assets import data_dir
from graspsim.cli import main

SETTINGS = settings(max_examples=20, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])
BH3 = yaml.safe_load((data_dir("models") / "bh3" / "hand.yaml").read_text())
JOINTS = sorted(BH3["poses"]["open"])
MAPPED = sorted(BH3["mapping"]["joints"])
NAME = st.text("abcdefghijklmnopqrstuvwxyz_.", min_size=1, max_size=12)
WRONG = st.one_of(st.sampled_from(["lots", "", "[", "yes"]), st.integers(-5, 5),
                  st.lists(st.integers(0, 3), max_size=3),
                  st.dictionaries(st.sampled_from(["a", "b"]), st.integers(0, 2), max_size=2))


@st.composite
def broken_hands(draw) -> tuple[dict, str]:
    """The shipped BH3 spec with one generated mistake, and the field the error must name."""
    data = copy.deepcopy(BH3)
    kind = draw(st.sampled_from(["unknown_key", "pose", "channel", "path", "type"]))
    if kind == "unknown_key":
        key = draw(NAME.filter(lambda k: k not in BH3))
        data[key] = draw(WRONG)
        return data, key
    if kind == "pose":
        joint = draw(st.sampled_from(JOINTS))
        sign = draw(st.sampled_from([1, -1]))
        data["poses"][draw(st.sampled_from(sorted(data["poses"])))][joint] = sign * draw(
            st.floats(400, 1e6))
        return data, joint
    if kind == "channel":
        joint = draw(st.sampled_from(MAPPED))
        data["mapping"]["joints"][joint] = {"from": draw(NAME.map(lambda s: "no." + s))}
        return data, "mapping.joints"
    if kind == "path":
        name = draw(st.sampled_from(["../evil.obj", "../../x/y.stl", "/etc/evil.obj",
                                     "sub/../../evil.obj"]))
        data["palm"]["collision"] = [{"type": "mesh", "filename": name}]
        return data, "palm.collision"
    field = draw(st.sampled_from(["palm", "fingers", "poses", "mapping", "approach_axis",
                                  "units", "palm_frame", "grasps"]))
    data[field] = draw(WRONG.filter(lambda v, f=field: type(v) is not type(BH3[f])))
    return data, field


def _run(capsys, argv) -> tuple[int, str]:
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


@SETTINGS
@given(case=broken_hands())
def test_broken_hand_specs_are_refused_in_one_line(case, capsys):
    data, field = case
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "myhand"
        folder.mkdir()
        (folder / "hand.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
        code, err = _run(capsys, ["hands", "check", folder / "hand.yaml"])
        assert code == 2, (field, err)
        assert err.count("\n") == 1 and "Traceback" not in err, err
        assert "hand.yaml" in err and field in err, (field, err)
        # the writing command refuses the same way and leaves no output behind
        out = Path(tmp) / "out"
        code, err = _run(capsys, ["hands", "build", folder / "hand.yaml", "-o", out])
        assert code == 2 and err.count("\n") == 1 and "hand.yaml" in err, err
        assert not (out / "hand.urdf").exists()
        assert sorted(p.name for p in folder.iterdir()) == ["hand.yaml"]  # no URDF written


GOOD = "".join(["# units: raw\ntime,thumb.rotation,thumb.mcp,label\n"]
               + [f"{i / 100:.2f},{100 + i},{50 + i},{'flat' if i < 10 else 'fist'}\n"
                  for i in range(20)])


@SETTINGS
@given(cut=st.integers(0, len(GOOD) - 1), junk=st.binary(min_size=1, max_size=8),
       existing=st.booleans())
def test_a_bad_recording_leaves_no_corrupt_output(cut, junk, existing, capsys):
    """`glove calibrate` and `glove replay`-style writers: no output, or the old one, intact."""
    from graspsim.glove.calibration import Calibration

    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "r.csv"
        src.write_bytes(GOOD.encode()[:cut] + junk + GOOD.encode()[cut:])
        out = Path(tmp) / "cal.yaml"
        before = None
        if existing:
            out.write_text("old calibration\n")
            before = out.read_bytes()
        code, err = _run(capsys, ["glove", "calibrate", src, "-o", out])
        assert code in (0, 2) and "Traceback" not in err, err
        if code == 2:
            assert err.count("\n") == 1 and ("r.csv" in err or "cal.yaml" in err), err
            assert (out.read_bytes() == before) if existing else not out.exists()
        else:
            Calibration.load(out)


@st.composite
def damaged_training_sets(draw) -> tuple[int, str, int]:
    """(which file, kind of damage, which data line) for a small training set."""
    return (draw(st.integers(0, 9)),
            draw(st.sampled_from(["cut", "nan", "bytes", "swap", "range", "header"])),
            draw(st.integers(1, 150)))


def _damage(text: str, kind: str, i: int) -> bytes:
    lines = text.splitlines(keepends=True)
    start = next(k for k, line in enumerate(lines) if line.startswith("time,")) + 1
    j = min(start + i, len(lines) - 2)
    if kind == "cut":
        lines[j] = lines[j][: len(lines[j]) // 2] + "\n"
    elif kind in ("nan", "range"):  # the first channel's value becomes NaN or 300 (> 255)
        head, _, rest = lines[j].partition(",")
        lines[j] = head + ("," + ("nan" if kind == "nan" else "300") + ",") + rest.split(",", 1)[1]
    elif kind == "swap":
        lines[j], lines[j + 1] = lines[j + 1], lines[j]
    elif kind == "header":
        lines = lines[:start]
    data = "".join(lines).encode()
    if kind == "bytes":
        pos = sum(len(x.encode()) for x in lines[:j]) + 3
        data = data[:pos] + b"\xff\xfe" + data[pos:]
    return data


TRAIN_FILES = [data_dir("recordings") / "synthetic" / "s01" / f"{g}_{k:02d}.csv"
               for g in ("chuck", "cylindrical", "hook", "lateral_pinch", "power") for k in (1, 2)]


@settings(max_examples=6, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(case=damaged_training_sets())
def test_a_bad_training_file_leaves_no_classifier_behind(case, capsys):
    """`classify train -o DIR` with one damaged recording: refused in one line, and DIR holds
    no manifest, parameters or weights (a half-written classifier is never left)."""
    which, kind, line = case
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "data"
        data.mkdir()
        for k, f in enumerate(TRAIN_FILES):
            text = f.read_text()
            (data / f.name).write_bytes(_damage(text, kind, line) if k == which else text.encode())
        out = Path(tmp) / "model"
        code, err = _run(capsys, ["classify", "train", "--data", data, "--model", "gmm",
                                  "--cv", "none", "-o", out, "--json"])
        assert code == 2, (kind, err)
        assert err.count("\n") == 1 and TRAIN_FILES[which].name in err, err
        assert "Traceback" not in err
        left = sorted(p.name for p in out.iterdir()) if out.exists() else []
        assert not {"manifest.json", "params.npz", "mlp.pt"} & set(left), left
        assert not [n for n in left if ".partial-" in n], left
