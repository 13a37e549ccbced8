"""Bad URDFs refused by `hands import` with an error naming the file and the element."""

from __future__ import annotations

import pytest

from graspsim.errors import SpecError
from graspsim.handimport.structure import check_structure


def _urdf(tmp_path, body: str):
    path = tmp_path / "bad.urdf"
    path.write_text(f'<?xml version="1.0"?>\n<robot name="bad">\n{body}\n</robot>\n')
    return path


def _joint(name, parent, child):
    return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/>'
            f'<child link="{child}"/><axis xyz="0 1 0"/>'
            '<limit lower="0" upper="1" effort="1" velocity="1"/></joint>')


LINKS = '<link name="a"/><link name="b"/><link name="c"/>'


@pytest.mark.parametrize("body, where, words", [
    (LINKS + _joint("ab", "a", "b") + _joint("bc", "b", "c") + _joint("ca", "c", "a"),
     "joint", "no tree root"),
    (LINKS + _joint("ab", "a", "b") + _joint("cb", "c", "b"), "joint cb.child",
     "already has the parent joint 'ab'"),
    (LINKS + _joint("ab", "a", "b"), "link", "several root links ['a', 'c']"),
    ('<link name="a"/><link name="b"/><link name="c"/><link name="d"/>'
     + _joint("ab", "a", "b") + _joint("cd", "c", "d") + _joint("dc2", "d", "c"),
     "link c", "['c', 'd'] form a cycle"),
    (LINKS + _joint("ab", "a", "b") + _joint("bx", "b", "x"), "joint bx.child",
     "unknown link 'x'"),
    (LINKS + _joint("aa", "a", "a"), "joint aa", "a cycle"),
    ('<link name="a"/><link name="a"/>', "link a", "duplicate link name"),
    ('<link name="a"/>' + '<joint name="j" type="revolute"><parent link="a"/></joint>',
     "joint j", "missing <child"),
])
def test_bad_trees_name_the_element(tmp_path, body, where, words):
    path = _urdf(tmp_path, body)
    with pytest.raises(SpecError) as err:
        check_structure(path)
    assert err.value.source == str(path)
    assert err.value.field == where
    assert words in str(err.value)


def test_a_cycle_below_the_root_is_named(tmp_path):
    """b -> c -> d -> b hangs off nothing: b has its one parent (d) in the cycle."""
    body = ('<link name="b"/><link name="c"/><link name="d"/>'
            + _joint("bc", "b", "c") + _joint("cd", "c", "d") + _joint("db", "d", "b"))
    with pytest.raises(SpecError, match="link b: not reachable from the root 'r'.*cycle"):
        check_structure(_urdf(tmp_path, '<link name="r"/>' + body))


def test_malformed_xml_names_the_file(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text("<robot><link name='a'></robot>")
    with pytest.raises(SpecError, match="broken.urdf: cannot parse URDF"):
        check_structure(path)


def test_a_tree_gives_its_root(tmp_path):
    path = _urdf(tmp_path, LINKS + _joint("ab", "a", "b") + _joint("bc", "b", "c"))
    assert check_structure(path) == "a"
