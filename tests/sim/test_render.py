"""Renders people can read: framed on the subject, with a title band and a scale bar."""

import cv2
import numpy as np
import pytest
import trimesh

from graspsim.cli import main
from graspsim.sim.render import BACKGROUND, SCALE_BARS, Picture, _nice_bar, panel


def read(path) -> np.ndarray:
    img = cv2.imread(str(path))
    assert img is not None, path
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def subject_box(img: np.ndarray, top: int = 40, bottom: int = 34):
    """Bounding box (r0, r1, c0, c1) of pixels that are not background, in the panel body."""
    body = img[top:img.shape[0] - bottom]
    mask = np.abs(body.astype(int) - BACKGROUND).sum(axis=2) > 30
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    return rows[0] + top, rows[-1] + top, cols[0], cols[-1]


def test_a_grasp_posture_render_is_centred_and_framed_with_title_and_scale_bar(tmp_path):
    out = tmp_path / "sah.png"
    assert main(["hands", "render", "sah", "--grasp", "cylindrical", "--stage", "closed",
                 "-o", str(out), "--width", "400", "--height", "360"]) == 0
    img = read(out)
    assert img.shape == (360, 400, 3)
    title = img[:34]
    assert (title == 255).all(axis=2).mean() > 0.8 and (title.sum(axis=2) < 200).any()
    r0, r1, c0, c1 = subject_box(img)
    assert abs((c0 + c1) / 2 - 200) < 20  # centred
    assert (c1 - c0) > 0.6 * 384 or (r1 - r0) > 0.6 * (360 - 64)  # framed: fills the panel
    bar = img[-20:-8, 10:200]
    assert (bar.sum(axis=2) < 60).sum() > 100  # a black bar


def test_preshape_and_closed_postures_differ(tmp_path):
    paths = [tmp_path / f"{stage}.png" for stage in ("preshape", "closed")]
    for stage, path in zip(("preshape", "closed"), paths, strict=True):
        assert main(["hands", "render", "bh3", "--grasp", "power", "--stage", stage,
                     "-o", str(path), "--width", "240", "--height", "240"]) == 0
    a, b = (read(p).astype(int) for p in paths)
    assert np.abs(a - b).mean() > 2


def test_compare_writes_one_sheet_with_the_hands_side_by_side(tmp_path):
    out = tmp_path / "sheet.png"
    assert main(["hands", "render", "--compare", "bh3,sah,human", "--grasp", "chuck",
                 "-o", str(out), "--width", "240", "--height", "240"]) == 0
    img = read(out)
    assert img.shape[1] == 3 * 240 and img.shape[0] > 240
    for k in range(3):  # a hand in every panel
        part = img[80:-34, k * 240 + 4:(k + 1) * 240 - 4]
        assert (np.abs(part.astype(int) - BACKGROUND).sum(axis=2) > 30).mean() > 0.03


@pytest.mark.parametrize("argv, message", [
    (["hands", "render", "sah", "--grasp", "juggle"], "juggle"),
    (["hands", "render", "sah", "--stage", "closed"], "--stage"),
    (["hands", "render", "--compare", "sah"], "--compare"),
    (["hands", "render", "sah", "--pose", "nope"], "nope"),
])
def test_bad_render_requests_are_one_line_errors(argv, message, tmp_path, capsys):
    assert main([*argv, "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_trial_png_shows_the_grasp_at_the_end_of_the_squeeze(tmp_path, capsys):
    out = tmp_path / "trial.png"
    assert main(["trial", "--hand", "bh3", "--object", "can_66", "--grasp", "cylindrical",
                 "--png", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    img = read(out)
    assert img.shape == (640, 800, 3)
    # the object's colour (can_66 is bluish grey) and the hand's grey are both in the picture
    assert np.abs(img[40:-34].astype(int) - BACKGROUND).sum(axis=2).mean() > 20


def test_objects_render_shows_an_imported_mesh_even_when_a_same_named_file_is_here(
        tmp_path, monkeypatch):
    box = trimesh.creation.box((0.04, 0.05, 0.06))
    box.export(tmp_path / "block.obj")
    assert main(["objects", "import", str(tmp_path / "block.obj"), "--name", "block",
                 "--mass", "0.1", "-o", str(tmp_path / "objects" / "block")]) == 0
    here = tmp_path / "cwd"
    here.mkdir()
    trimesh.creation.box((40.0, 50.0, 60.0)).export(here / "block.obj")  # in millimetres
    monkeypatch.chdir(here)
    out = tmp_path / "block.png"
    assert main(["objects", "render", str(tmp_path / "objects" / "block"), "-o", str(out),
                 "--width", "320", "--height", "320"]) == 0
    img = read(out)
    grey = (np.abs(img.astype(int) - [178, 178, 178]).sum(axis=2) < 60)[40:-34]
    assert grey.mean() > 0.1  # the block's grey, not an empty table


def test_the_scale_bar_is_a_round_length_near_a_fifth_of_the_width():
    assert _nice_bar(1000.0, 500) == 0.1  # 100 px / (1000 px/m) = 0.1 m
    assert _nice_bar(2000.0, 500) == 0.05
    assert all(_nice_bar(s, 640) in SCALE_BARS for s in (50.0, 800.0, 1e5))
    pic = Picture(np.zeros((50, 100, 3), dtype=np.uint8), px_per_m=1000.0)
    img = panel(pic, 300, 200, "t", px_per_m=2000.0)  # doubled: 200 x 100 px
    r0, r1, c0, c1 = subject_box(img, 34, 30)
    assert c1 - c0 + 1 == 200 and r1 - r0 + 1 == 100
