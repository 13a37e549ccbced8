"""The kinematic structure of a URDF checked before it is read: one root, no cycles, known links.

``graspsim.model.urdf.read_urdf`` orders the joints depth-first from the root and assumes a
tree; a file with a cycle or a link with two parents would loop or lose joints there, so this
check runs first and names the file and the element.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from graspsim.errors import SpecError


def check_structure(path: Path) -> str:
    """The root link of the URDF at ``path``; SpecError naming the element when the links and
    joints do not form one tree (malformed XML, unknown or duplicate links, two parents,
    cycles, several or no roots)."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise SpecError(path, None, f"cannot parse URDF: {exc}") from None
    if root.tag != "robot":
        raise SpecError(path, root.tag, "expected a <robot> element at the top")
    links: list[str] = []
    for i, link in enumerate(root.findall("link")):
        name = link.get("name")
        if not name:
            raise SpecError(path, f"link[{i}]", "a <link> without a name")
        if name in links:
            raise SpecError(path, f"link {name}", "duplicate link name")
        links.append(name)
    if not links:
        raise SpecError(path, "robot", "no <link> elements")
    parent_of: dict[str, str] = {}
    children: dict[str, list[str]] = {}
    for i, joint in enumerate(root.findall("joint")):
        name = joint.get("name") or f"joint[{i}]"
        ends = {}
        for tag in ("parent", "child"):
            el = joint.find(tag)
            link = el.get("link") if el is not None else None
            if not link:
                raise SpecError(path, f"joint {name}", f"missing <{tag} link=...>")
            if link not in links:
                raise SpecError(path, f"joint {name}.{tag}", f"unknown link {link!r}")
            ends[tag] = link
        if ends["child"] in parent_of:
            raise SpecError(path, f"joint {name}.child",
                            f"link {ends['child']!r} already has the parent joint "
                            f"{parent_of[ends['child']]!r} (a link has one parent in a tree)")
        if ends["child"] == ends["parent"]:
            raise SpecError(path, f"joint {name}", "joins a link to itself (a cycle)")
        parent_of[ends["child"]] = name
        children.setdefault(ends["parent"], []).append(ends["child"])
    roots = [n for n in links if n not in parent_of]
    if not roots:
        raise SpecError(path, "joint", "no tree root: every link is some joint's child (a cycle)")
    if len(roots) > 1:
        raise SpecError(path, "link", f"several root links {roots} (links no joint connects; "
                                      "a hand is one tree)")
    seen, stack = {roots[0]}, [roots[0]]
    while stack:
        for child in children.get(stack.pop(), []):
            seen.add(child)
            stack.append(child)
    lost = [n for n in links if n not in seen]
    if lost:
        raise SpecError(path, f"link {lost[0]}",
                        f"not reachable from the root {roots[0]!r}: the joints of {lost} "
                        "form a cycle")
    return roots[0]
