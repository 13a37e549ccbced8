from types import SimpleNamespace

import pytest

from graspsim.classify.choice import CONFIDENCE_THRESHOLD, choose_preshape
from graspsim.types import GraspPrediction


def _hand():
    g = SimpleNamespace
    return g(poses={"open": {"j1": 0.0, "j2": 0.1}, "zero": {}, "closed": {}},
             grasps={"power": g(preshape={"j1": 0.5, "j2": 0.6}, closed={}),
                     "chuck": g(preshape={"j1": 0.2, "j2": 0.9}, closed={})})


def test_confident_prediction_uses_the_grasp_preshape():
    p = GraspPrediction("power", {"power": 0.8, "chuck": 0.2})
    assert choose_preshape(p, _hand()) == ("power", {"j1": 0.5, "j2": 0.6})


def test_below_threshold_or_unknown_type_is_unknown_and_open():
    hand = _hand()
    low = GraspPrediction("chuck", {"power": 0.3, "chuck": 0.45, "hook": 0.25})
    assert choose_preshape(low, hand) == ("unknown", {"j1": 0.0, "j2": 0.1})
    assert choose_preshape(low, hand, threshold=0.4)[0] == "chuck"
    other = GraspPrediction("hook", {"hook": 0.99})
    assert choose_preshape(other, hand)[0] == "unknown"
    with pytest.raises(ValueError):
        choose_preshape(low, hand, threshold=1.5)


def test_with_a_shipped_hand():
    hands = pytest.importorskip("graspsim.hands")
    hand = hands.load_hand("bh3")
    label, posture = choose_preshape(GraspPrediction("cylindrical", {"cylindrical": 0.9}), hand)
    assert label == "cylindrical" and posture == dict(hand.grasps["cylindrical"].preshape)
    assert set(posture) <= set(hand.independent_joints)


def test_one_confidence_threshold_for_the_session_and_the_preshape():
    from graspsim.pipeline import SessionConfig

    assert SessionConfig().threshold == CONFIDENCE_THRESHOLD == 0.5
