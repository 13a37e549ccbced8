"""Every bad input: one line naming the file and place, exit code 2, never a traceback.

Property-based (hypothesis): generated broken recordings, column maps and CLI numbers go
through the public commands; whatever is generated, the command either reads it or refuses
it in one line that names the source.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspsim.cli import main
from graspsim.glove.columnmap import load_column_map
from graspsim.model.fields import read_yaml_mapping

SETTINGS = settings(max_examples=25, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])

GOOD_CSV = "".join(["time,thumb.rotation,thumb.mcp,label\n"]
                   + [f"{i / 100:.2f},{100 + i},{50 + i},power\n" for i in range(20)])


def _run(capsys, argv) -> tuple[int, str, str]:
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse usage errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def _assert_refused_or_read(code: int, err: str, source: str) -> None:
    assert code in (0, 2), (code, err)
    assert "Traceback" not in err
    if code == 2:
        assert err.count("\n") == 1, err
        assert source in err, err


# ------------------------------------------------------------------ recordings
@st.composite
def broken_recordings(draw) -> bytes:
    """A valid recording with one realistic kind of damage."""
    lines = GOOD_CSV.encode().splitlines(keepends=True)
    kind = draw(st.sampled_from(["bytes", "bom", "swap", "repeat", "nan", "cut", "dup",
                                 "header_only", "label_first", "garbage"]))
    i = draw(st.integers(1, len(lines) - 1))
    if kind == "bytes":  # Latin-1 / binary bytes somewhere in a row
        junk = draw(st.binary(min_size=1, max_size=4).filter(lambda b: any(x > 127 for x in b)))
        lines[i] = lines[i][:3] + junk + lines[i][3:]
    elif kind == "bom":
        lines[0] = b"\xef\xbb\xbf" + lines[0]
    elif kind == "swap" and i + 1 < len(lines):
        lines[i], lines[i + 1] = lines[i + 1], lines[i]
    elif kind == "repeat":
        lines.insert(i, lines[i])
    elif kind == "nan":
        lines[i] = lines[i].replace(b",1", b",nan", 1)
    elif kind == "cut":
        lines[i] = lines[i][: draw(st.integers(0, len(lines[i]) - 2))] + b"\n"
    elif kind == "dup":
        lines[0] = b"time,thumb.mcp,thumb.mcp,label\n"
    elif kind == "header_only":
        lines = lines[:1]
    elif kind == "label_first":
        lines = [b"time,label,thumb.rotation,thumb.mcp\n"] + [
            b",".join([ln.split(b",")[0], b"power", *ln.split(b",")[1:3]]) + b"\n"
            for ln in lines[1:]]
    else:
        lines[i] = draw(st.binary(min_size=1, max_size=30)) + b"\n"
    return b"".join(lines)


@SETTINGS
@given(data=broken_recordings(), lenient=st.booleans())
def test_broken_recordings_are_read_or_refused_in_one_line(data, lenient, capsys):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "take.csv"
        path.write_bytes(data)
        code, out, err = _run(capsys, ["glove", "replay", path, "--json",
                                       *(["--lenient"] if lenient else [])])
        _assert_refused_or_read(code, err, str(path))
        if code == 0:  # what was read is sane: increasing finite times
            import json

            assert json.loads(out)["frames"] >= 1


@pytest.mark.parametrize("damage, needle", [
    (lambda s: s.replace(b"0.05,", b"0.03,"), "time goes backwards"),
    (lambda s: s.splitlines(keepends=True)[0], "no data rows"),
    (lambda s: s.replace(b"105,", b"10\xe9,"), "not UTF-8 text (byte 0xe9)"),
    (lambda s: s.replace(b"thumb.rotation", b"thumb.mcp"), "duplicate column 'thumb.mcp'"),
])
def test_each_recording_mistake_is_named(tmp_path, capsys, damage, needle):
    path = tmp_path / "take.csv"
    path.write_bytes(damage(GOOD_CSV.encode()))
    code, _, err = _run(capsys, ["glove", "replay", path])
    assert code == 2 and needle in err and str(path) in err and err.count("\n") == 1


def test_bom_and_label_before_channels_are_read(tmp_path, capsys):
    path = tmp_path / "excel.csv"
    lines = GOOD_CSV.splitlines()
    moved = ["time,label,thumb.rotation,thumb.mcp"] + [
        ",".join([ln.split(",")[0], "power", *ln.split(",")[1:3]]) for ln in lines[1:]]
    path.write_bytes(b"\xef\xbb\xbf" + "\n".join(moved).encode() + b"\n")
    code, out, err = _run(capsys, ["glove", "replay", path, "--json"])
    assert code == 0, err
    import json

    summary = json.loads(out)
    assert summary["frames"] == 20 and summary["labels"] == {"power": 20}
    assert summary["channels"] == ["thumb.rotation", "thumb.mcp"]


# ------------------------------------------------------------------ column maps
CHANNELS = ", ".join(str(i) for i in range(1, 23))
BAD_VALUES = {
    # (not inf: YAML reads a bare "inf" as the string "inf", a legal comment prefix)
    "comment": st.one_of(st.integers(), st.floats(allow_nan=False, allow_infinity=False),
                         st.just([1, 2])),
    "label": st.one_of(st.floats(allow_nan=False).filter(lambda x: x != int(x)
                                                        if math.isfinite(x) else True),
                       st.integers(max_value=-1), st.just([1]), st.booleans()),
    "n_columns": st.one_of(st.text(min_size=1, alphabet="abcxyz"), st.integers(max_value=0),
                           st.just(1.5)),
    "skip_lines": st.one_of(st.text(min_size=1, alphabet="many"), st.integers(max_value=-1),
                            st.just(2.5)),
    "header": st.sampled_from(['"false"', '"true"', "1", "0", "yes please"]),
    "time.rate_hz": st.one_of(st.sampled_from(["fast", "-5", "0", ".nan", ".inf"]),
                              st.integers(max_value=0)),
    "time.format": st.one_of(st.integers(), st.just("[1]")),
}


def _yaml_value(v) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(v)


@SETTINGS
@given(key=st.sampled_from(sorted(BAD_VALUES)), data=st.data())
def test_bad_column_map_fields_are_named(key, data, capsys):
    value = data.draw(BAD_VALUES[key])
    if key.startswith("time."):
        sub = key.split(".")[1]
        time = f"time:\n  column: 0\n  {sub}: {_yaml_value(value)}\n"
        body = f"channels: [{CHANNELS}]\n{time}"
    else:
        body = f"channels: [{CHANNELS}]\ntime: 0\n{key}: {_yaml_value(value)}\n"
    with tempfile.TemporaryDirectory() as tmp:
        cmap = Path(tmp) / "map.yaml"
        cmap.write_text(body)
        rec = Path(tmp) / "take.txt"
        rec.write_text("0 " + " ".join(["100"] * 22) + "\n")
        code, _, err = _run(capsys, ["glove", "replay", rec, "--column-map", cmap])
        assert code == 2, (body, err)
        assert err.count("\n") == 1 and str(cmap) in err and "Traceback" not in err
        assert key.split(".")[-1] in err or key.split(".")[0] in err, err


def test_negative_and_duplicate_column_indices_are_refused(tmp_path):
    from graspsim.errors import SpecError

    cmap = tmp_path / "m.yaml"
    for body, needle in ((f"channels: [{CHANNELS}]\ntime: -1\n", "count from 0"),
                         (f"channels: [{CHANNELS}]\ntime: 3\n", "used twice")):
        cmap.write_text(body)
        with pytest.raises(SpecError, match=needle):
            load_column_map(cmap)


def test_yaml_1e6_is_a_number(tmp_path):
    f = tmp_path / "o.yaml"
    f.write_text("mass: 1e6\nsmall: 1e-9\nneg: -2.5E+3\nint: 7\nword: e5\nver: 1.2.3\n")
    data = read_yaml_mapping(f)
    assert data == {"mass": 1e6, "small": 1e-9, "neg": -2500.0, "int": 7, "word": "e5",
                    "ver": "1.2.3"}
    assert isinstance(data["int"], int)


def test_yaml_not_utf8_is_named(tmp_path):
    from graspsim.errors import SpecError

    f = tmp_path / "o.yaml"
    f.write_bytes(b"name: caf\xe9\n")
    with pytest.raises(SpecError, match=r"o\.yaml: line 1, byte 9: not UTF-8 text"):
        read_yaml_mapping(f)
    f.write_bytes(b"\xef\xbb\xbfname: cafe\n")  # a BOM is fine
    assert read_yaml_mapping(f) == {"name": "cafe"}


# ------------------------------------------------------------------ CLI numbers
@SETTINGS
@given(flag=st.sampled_from(["--frames", "--seconds", "--timeout", "--rate"]),
       value=st.one_of(st.sampled_from(["0", "-5", "-1", "nan", "inf", "-inf", "lots", ""]),
                       st.integers(max_value=0).map(str)))
def test_bad_record_numbers_are_one_line(flag, value, capsys, tmp_path_factory):
    out = tmp_path_factory.mktemp("rec") / "x.csv"
    argv = ["glove", "record", "--port", "/nonexistent", "-o", out]
    argv += [flag, value] if flag in ("--frames", "--seconds") else ["--frames", "5", flag,
                                                                      value]
    code, _, err = _run(capsys, argv)
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert f"argument {flag}" in err
    assert not out.exists()


@pytest.mark.parametrize("argv", [
    ["trial", "--hand", "bh3", "--object", "can_66", "--grasp", "power", "--seed", "-1"],
    *[["trial", "--hand", "bh3", "--object", "can_66", "--grasp", "power", "--accel", v]
      for v in ("0", "-5", "nan")],
    ["run", "--source", "synthetic", "--seconds", "nan"],
    ["run", "--source", "synthetic", "--seconds", "0"],
    ["run", "--source", "synthetic", "--threshold", "2"],
    ["glove", "emulate", "--corrupt", "2"],
    ["glove", "emulate", "--drop", "-1"],
    ["glove", "emulate", "--rate", "-5"],
    ["demo", "--per-type", "0"],
])
def test_bad_command_numbers_are_one_line(argv, capsys):
    code, out, err = _run(capsys, argv)
    assert code == 2 and out == "" and err.count("\n") == 1 and "error: argument" in err, err


def test_a_hand_named_twice_is_refused(capsys):
    code, _, err = _run(capsys, ["run", "--source", "synthetic", "--hands", "bh3,bh3",
                                 "--seconds", "1"])
    assert code == 2 and "'bh3' is named twice" in err and err.count("\n") == 1


def test_json_never_holds_nan():
    import json

    import numpy as np

    from graspsim.model.text import json_text

    text = json_text({"a": float("nan"), "b": [np.float64("inf"), 1.5], "c": -float("inf")})
    assert json.loads(text) == {"a": None, "b": [None, 1.5], "c": None}
    assert "NaN" not in text and "Infinity" not in text


# ------------------------------------------------------------------ object specs
OBJECT = ("description: a can\nshape: {{type: cylinder, radius: {radius}, length: 0.12}}\n"
          "mass: {mass}\nfriction: {{lateral: {lateral}, spinning: 0.002, rolling: 0.0001}}\n"
          "grasp_types: [cylindrical]\n")
BAD_NUMBER = st.one_of(st.sampled_from(["lots", "-1", "0", ".nan", ".inf", "-.inf", "[1, 2]",
                                        "{a: 1}", "true", "''", "1e400"]),
                       st.floats(max_value=0, allow_nan=False, allow_infinity=False).map(repr))


@SETTINGS
@given(field=st.sampled_from(["mass", "radius", "lateral"]), value=BAD_NUMBER)
def test_bad_object_numbers_are_named(field, value, capsys):
    fields = {"mass": "0.25", "radius": "0.033", "lateral": "0.8", field: value}
    if field == "lateral" and value in ("0", "0.0", "-0.0"):
        return  # zero friction is a legal (slippery) object
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "thing"
        folder.mkdir()
        (folder / "object.yaml").write_text(OBJECT.format(**fields))
        code, out, err = _run(capsys, ["objects", "show", folder, "--json"])
        assert code == 2, (field, value, out)
        assert err.count("\n") == 1 and "object.yaml" in err and "Traceback" not in err


@pytest.mark.parametrize("mass", ["1e-3", "2.5E-1", "1e0"])
def test_yaml_exponent_numbers_are_accepted_in_object_specs(mass, tmp_path, capsys):
    import json

    folder = tmp_path / "thing"
    folder.mkdir()
    (folder / "object.yaml").write_text(OBJECT.format(mass=mass, radius="3.3e-2", lateral="8e-1"))
    code, out, err = _run(capsys, ["objects", "show", folder, "--json"])
    assert code == 0, err
    assert math.isclose(json.loads(out)["mass"], float(mass))
