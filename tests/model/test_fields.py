"""The one typed YAML field reader: every mistake names the file and the dotted field."""

import math

import pytest

from graspsim.errors import SpecError
from graspsim.model.fields import FieldReader


def test_typed_fields_in_radians_from_degrees():
    r = FieldReader("hand.yaml", math.pi / 180.0)
    assert r.angle(90, "poses.open.j1") == pytest.approx(math.pi / 2)
    assert r.vector([1, 2, 3], "palm.origin.xyz") == (1.0, 2.0, 3.0)
    assert r.get({"a": 1}, "b", "grasps", default=None) is None


@pytest.mark.parametrize(("call", "field"), [
    (lambda r: r.number("x", "mapping.joints.j.gain"), "mapping.joints.j.gain"),
    (lambda r: r.number(0, "mass", positive=True), "mass"),
    (lambda r: r.vector([1, "a", 3], "rest.rpy"), "rest.rpy[1]"),
    (lambda r: r.get({}, "tip", "fingers[0]"), "fingers[0].tip"),
    (lambda r: r.name("", "fingers[1].name"), "fingers[1].name"),
])
def test_mistakes_name_the_dotted_field(call, field):
    with pytest.raises(SpecError) as info:
        call(FieldReader("x.yaml"))
    assert info.value.field == field and "x.yaml" in str(info.value)
