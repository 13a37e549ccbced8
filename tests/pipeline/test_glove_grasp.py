"""The glove in the loop: the mapped grasp is tried and refined, and the glove decides it."""

import pytest

from graspsim.hands import load_hand
from graspsim.pipeline.session import Session, SessionConfig
from graspsim.types import GraspPrediction


@pytest.fixture(scope="module")
def human_hold():
    """A human cylindrical hold posture (22 joints), as the glove gives it at a hold."""
    human = load_hand("human")
    return human.expand(human.grasps["cylindrical"].closed)


def _tried(human22, mapping="direct", closing="mapped", grasp="glove", budget=8):
    """What a SAH session tries on can_66 at a cylindrical hold (a shipped plan exists)."""
    config = SessionConfig(hands=("sah",), object="can_66", mapping=mapping, closing=closing,
                           grasp=grasp, refine_budget=budget)
    with Session(config, classifier=None) as session:
        prediction = GraspPrediction("cylindrical", {"cylindrical": 1.0})
        outcome, _, _ = session._hand_trial(session.drivers["sah"], prediction, "cylindrical",
                                            "can_66", human22, {}, seed=5)
    return outcome


def test_closing_and_mapping_change_what_is_tried(human_hold):
    direct = _tried(human_hold)
    pmd = _tried(human_hold, mapping="pmd:3")
    typed = _tried(human_hold, closing="type")
    # the mapped grasp is what the glove gave: different mappings, different closed postures
    assert direct.mapped is not None and pmd.mapped is not None
    assert direct.mapped.plan_id != pmd.mapped.plan_id != typed.mapped.plan_id
    assert direct.mapped_closed != pmd.mapped_closed
    assert typed.mapped_closed is None  # closing=type: the grasp type's closed posture
    # the refined grasp is searched around the glove's: never the shipped plan
    assert {direct.result.plan_source, pmd.result.plan_source} == {"glove"}
    assert direct.result.plan_id != pmd.result.plan_id


def test_grasp_sources_ignore_the_glove_where_they_say_so(human_hold):
    library = _tried(human_hold, grasp="library")
    library_pmd = _tried(human_hold, grasp="library", mapping="pmd:3")
    assert library.result.plan_source == "library" and library.mapped is None
    assert library.result.plan_id == library_pmd.result.plan_id
    rule = _tried(human_hold, grasp="rule")
    assert rule.result.plan_source == "rule" and rule.result.plan_id != library.result.plan_id


def test_session_config_checks_the_grasp_source():
    with pytest.raises(Exception, match="grasp: expected one of glove"):
        SessionConfig(grasp="best")
    with pytest.raises(Exception, match="refine budget"):
        SessionConfig(refine_budget=0)
