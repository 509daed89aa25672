"""The kinematic tree of a URDF: its root link and its joints in Pinocchio's order.

urdfdom, which Pinocchio parses URDFs with, keeps joints in a name-sorted map, so Pinocchio numbers
them depth-first from the root link with sibling joints sorted by name, not in document order.
A link with two parents, a second root or a kinematic loop is an error naming the joints.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterator

from codesign.model.urdf_reader import UrdfChecker, element_name

__all__ = ["tree_order"]

_TREE_HINT = "a URDF describes one tree: every link but the root has exactly one parent joint"


def tree_order(checker: UrdfChecker, joints: list[ET.Element]) -> tuple[str, list[ET.Element]]:
    """The root link and the joints depth-first from it, siblings sorted by joint name.

    Raises:
        RobotModelError: A link has two parents, or the links do not form one tree.
    """
    parent_joint: dict[str, ET.Element] = {}
    children: dict[str, list[ET.Element]] = {}
    for joint in joints:
        child = _link_of(joint, "child")
        if (first := parent_joint.get(child)) is not None:
            text = f'<child> attribute link="{child}": link already has parent joint '
            text += f'"{element_name(first)}" (line {checker.lines[first]})'
            checker.error(joint, joint.find("child"), text, _TREE_HINT)
            checker.raise_first()
        parent_joint[child] = joint
        children.setdefault(_link_of(joint, "parent"), []).append(joint)
    link_els = {element_name(el): el for el in checker.root.findall("link")}
    roots = [name for name in link_els if name not in parent_joint]
    if len(roots) > 1:
        text = f'is a second root link (first: "{roots[0]}"); links must form one tree'
        checker.error(link_els[roots[1]], None, text, "connect it with a joint or remove it")
        checker.raise_first()
    order = list(_depth_first(roots[0], children)) if roots else []
    if len(order) < len(joints):
        seen = set(map(id, order))
        loop = _loop(next(j for j in joints if id(j) not in seen), parent_joint)
        start = min(range(len(loop)), key=lambda i: checker.lines[loop[i]])
        first, loop = loop[start], loop[start:] + loop[:start]
        text = f"closes a kinematic loop ({' -> '.join(map(element_name, [*loop, first]))})"
        checker.error(first, None, text, _TREE_HINT)
        checker.raise_first()
    return (roots[0] if roots else ""), order


def _loop(joint: ET.Element, parent_joint: dict[str, ET.Element]) -> list[ET.Element]:
    """The loop met walking up from `joint` (which reaches no root), parent to child."""
    path: list[ET.Element] = []
    current: ET.Element | None = joint
    while current is not None and current not in path:
        path.append(current)
        current = parent_joint.get(_link_of(current, "parent"))
    loop = path[path.index(current) :] if current is not None else path
    return loop[::-1]


def _depth_first(root: str, children: dict[str, list[ET.Element]]) -> Iterator[ET.Element]:
    stack = sorted(children.get(root, []), key=_name_key, reverse=True)
    while stack:
        joint = stack.pop()
        yield joint
        below = children.get(_link_of(joint, "child"), [])
        stack.extend(sorted(below, key=_name_key, reverse=True))


def _name_key(joint: ET.Element) -> bytes:
    """Byte order of the name, as in urdfdom's std::map of joints."""
    return element_name(joint).encode()


def _link_of(joint: ET.Element, tag: str) -> str:
    el = joint.find(tag)
    return el.get("link", "") if el is not None else ""
