"""The approach offset `hands import` infers for wrap grasps, and how the refine step keeps it."""

from __future__ import annotations

import numpy as np
import pytest

from graspsim.handimport.offsets import OFFSET_HOW, closed_tips, wrap_offset
from graspsim.handimport.refine import APPROACH_VARIANTS, choose_approach
from graspsim.handimport.writer import GraspEntry
from graspsim.hands import load_hand


def test_bh3_power_offset_is_where_its_author_put_the_object():
    """The shipped BH3 power offset (40, 0, 55 mm) was found by trials; the closed fingertips
    of its shipped posture (thumb included) meet there."""
    bh3 = load_hand("bh3")
    g = bh3.grasps["power"]
    np.testing.assert_allclose(wrap_offset(bh3, g.preshape, g.closed), g.approach["offset"],
                               atol=0.003)


def test_sah_power_offset_across_and_along_the_palm():
    """The SAH's shipped power offset (5 mm across, 65 mm along the palm) from its posture."""
    sah = load_hand("sah")
    g = sah.grasps["power"]
    got = wrap_offset(sah, g.preshape, g.closed)
    np.testing.assert_allclose(got[1:], g.approach["offset"][1:], atol=0.004)
    assert 0.03 < got[0] < 0.07  # out of the palm, in front of it


def test_fingers_that_do_not_move_are_left_out():
    bh3 = load_hand("bh3")
    g = bh3.grasps["power"]
    closed = dict(g.closed)
    for j in bh3.fingers[1].joints:  # the index stays at its pre-shape
        closed[j] = g.preshape.get(j, 0.0)
    tips = closed_tips(bh3, g.preshape, closed)
    assert len(tips) == 2
    np.testing.assert_allclose(wrap_offset(bh3, g.preshape, closed), tips.mean(axis=0),
                               atol=1e-4)


ENTRY = GraspEntry({"a": 0.0}, {"a": 1.0}, "kept posture")
OFFSET = (0.04, 0.0, 0.055)


def _counts(table: dict):
    """A count(variant) that looks the variant up (offset present, turn) in ``table``."""
    def count(variant: dict) -> int:
        turn = tuple(sorted((k, v) for k, v in variant.items() if k != "offset"))
        return table.get(("offset" in variant, turn), 0)
    return count


def test_offset_kept_only_when_it_holds_more_often():
    more = choose_approach("power", ENTRY, 3, 8, _counts({(True, ()): 5}), OFFSET)
    assert more.approach == {"offset": OFFSET}
    assert OFFSET_HOW in more.how and "held 5/8 against the default rule's 3/8" in more.how
    same = choose_approach("power", ENTRY, 3, 8, _counts({(True, ()): 3}), OFFSET)
    assert same.approach == {} and "not kept" in same.how


def test_turns_are_tried_on_top_of_the_kept_offset():
    flip = (("flip", True),)
    table = {(True, ()): 5, (True, flip): 7, (False, flip): 8}
    got = choose_approach("cylindrical", ENTRY, 2, 8, _counts(table), OFFSET)
    assert got.approach == {"offset": OFFSET, "flip": True}
    assert "approach offset+flip=True: held 7/8" in got.how


def test_no_offset_for_grasps_that_do_not_wrap():
    seen = []

    def count(variant):
        seen.append(dict(variant))
        return 0

    got = choose_approach("chuck", ENTRY, 1, 4, count, OFFSET)
    assert all("offset" not in v for v in seen) and len(seen) == len(APPROACH_VARIANTS["chuck"])
    assert got.approach == {} and "default rule" in got.how


@pytest.mark.parametrize("gtype", ["power", "cylindrical"])
def test_wrap_grasps_try_the_offset(gtype):
    seen = []

    def count(variant):
        seen.append(dict(variant))
        return 0

    choose_approach(gtype, ENTRY, 0, 8, count, OFFSET)
    assert seen[0] == {"offset": OFFSET}
