"""How `hands import` keeps a grasp type's posture: rule trials, or planned ones where blind."""

from __future__ import annotations

from graspsim.handimport.choice import blind_objects, choose_posture, planned_pool

#: rule trials held, candidate x object (ball, box, bottle, can), as the penta5 power import:
#: the first guess (0) holds little, the ball's searched posture (1) holds the ball and box,
#: the cylindrical first guess (2) a little; no candidate's rule plan holds the bottle or can
PENTA5_RULE = [[1, 0, 0, 0], [2, 2, 0, 0], [0, 1, 0, 0]]
#: planned trials held by each candidate as the search's centre (the measured shape: the ball's
#: posture holds nothing searched on the tall objects, the cylindrical first guess holds them)
PENTA5_PLANNED = {0: 3, 1: 4, 2: 7}


def _planned(table: dict[int, int], asked: list[int] | None = None):
    def planned(i: int) -> int:
        if asked is not None:
            asked.append(i)
        return table.get(i, 0)
    return planned


def test_blind_objects_are_those_no_candidate_held():
    assert blind_objects(PENTA5_RULE) == (2, 3)
    assert blind_objects([[1, 0], [0, 1]]) == ()
    assert blind_objects([]) == ()


def test_a_blind_wrap_choice_follows_the_planned_trials_not_the_rule_trials():
    """The rule trials would keep candidate 1; the searched trials hold most with 2."""
    for gtype in ("power", "cylindrical"):
        got = choose_posture(gtype, PENTA5_RULE, [0, 2], _planned(PENTA5_PLANNED))
        assert got.index == 2 and got.by_plans
        assert got.blind == (2, 3)
        assert got.planned == PENTA5_PLANNED


def test_rule_trials_decide_when_they_see_every_object():
    asked: list[int] = []
    got = choose_posture("power", [[1, 1], [2, 1], [0, 1]], [0, 2], _planned({2: 9}, asked))
    assert got.index == 1 and not got.by_plans and asked == []


def test_grasps_that_do_not_wrap_keep_the_rule_choice():
    asked: list[int] = []
    for gtype in ("hook", "lateral_pinch", "chuck"):
        got = choose_posture(gtype, PENTA5_RULE, [0, 2], _planned(PENTA5_PLANNED, asked))
        assert got.index == 1 and not got.by_plans
    assert asked == []


def test_the_pool_holds_the_first_guesses_then_the_best_by_rule():
    assert planned_pool([1, 4, 0, 4, 2], [0, 2], 3) == [0, 2, 1]
    assert planned_pool([1, 4, 0, 4, 2], [0], 3) == [0, 1, 3]
    assert planned_pool([1, 4, 0], [0, 2], 5) == [0, 2, 1]
    asked: list[int] = []
    choose_posture("power", [[0, 0], [2, 0], [1, 0], [3, 0]], [0, 2], _planned({}, asked))
    assert asked == [0, 2, 3]  # within the budget: three searches, not four


def test_planned_ties_go_to_more_rule_trials_then_the_earlier():
    got = choose_posture("power", [[1, 0], [2, 0], [2, 0]], [0], _planned({0: 5, 1: 5, 2: 5}))
    assert got.index == 1
    got = choose_posture("power", [[2, 0], [2, 0]], [0, 1], _planned({0: 5, 1: 5}))
    assert got.index == 0


class _Result:
    def __init__(self, success: bool):
        self.success = success


class _FakeRunner:
    """A TrialRunner stand-in: no search places the hand; a rule trial holds by the table
    ``rule[(closed posture's value of joint j, object)]`` (no physics)."""

    def __init__(self, rule: dict):
        self.rule = rule

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return None

    def resolve(self, request):
        from graspsim.errors import GraspSimError

        raise GraspSimError("no plan here")

    def run(self, request, *a, **k):
        key = (dict(request.closed)["j"], request.object)
        return _Result(request.seed < self.rule.get(key, 0))


def test_refine_keeps_the_planned_choice_of_a_blind_wrap_grasp(monkeypatch, tmp_path):
    """refine_postures, wired: the power first guess (j=1) holds the ball by rule trials, the
    cylindrical first guess (j=2) nothing, no candidate the can (blind); the searched trials
    hold most with j=2, so power keeps the cylindrical first guess. With the rule choice (the
    regression) power would keep j=1. The planned trials see every type's posture (the search's
    posture basis is built from them all)."""
    import graspsim.handimport.refine as refine
    import graspsim.sim.request as request

    monkeypatch.setattr(refine, "reference_objects", lambda g, n: ["ball", "can"])
    monkeypatch.setattr(request, "TrialRunner", lambda: _FakeRunner({(1.0, "ball"): 2}))
    monkeypatch.setattr(refine, "planned_held",
                        lambda runner, hand, g, objs, postures, cfg:
                        {1.0: 1, 2.0: 3}[postures[g][1]["j"]] if len(postures) == 2 else 9)
    guesses = {"power": ({"j": 0.0}, {"j": 1.0}), "cylindrical": ({"j": 0.0}, {"j": 2.0})}
    got = refine.refine_postures(tmp_path, guesses,
                                 refine.RefineConfig(approach_variants=False))
    assert got["power"].closed == {"j": 2.0}
    assert "the first guess of the cylindrical grasp" in got["power"].how
    assert "chosen by planned trials" in got["power"].how and "blind on can" in got["power"].how
    assert got["cylindrical"].closed == {"j": 2.0}  # 3 planned trials against 1
