"""Which URDF joints belong to a gripper: the joints `robot.lock_grippers = true` locks.

A co-design sizes the motors that move the payload; a gripper's fingers only hold it. Public
URDFs ship the fingers as prismatic (Panda) or revolute (Z1, SO-100, Talos) joints, so they are
found by name: a movable joint whose name contains one of `GRIPPER_WORDS` is a gripper joint,
and so is every movable joint below one in the tree (a finger tip on a finger). Link names are
not used: the SO-100's wrist roll joint moves a link called "gripper".
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

GRIPPER_WORDS = ("grip", "finger", "jaw", "claw", "thumb")
_GRIPPER_NAME = re.compile("|".join(GRIPPER_WORDS), re.IGNORECASE)


def looks_like_gripper(name: str) -> bool:
    """Whether a joint or link name reads like part of a gripper ("panda_finger_joint1")."""
    return _GRIPPER_NAME.search(name) is not None


def gripper_joints(path: Path) -> tuple[str, ...]:
    """Movable joints of the URDF at `path` that belong to a gripper, in document order.

    A file that does not parse gives no joints: `check_urdf` reports what is wrong with it.
    """
    root = _root(path)
    if root is None:
        return ()
    movable = _movable(root)
    children: dict[str, list[str]] = {}
    for joint in root.findall("joint"):
        children.setdefault(_link(joint, "parent"), []).append(_link(joint, "child"))
    gripper_links: set[str] = set()
    for joint in movable:
        if looks_like_gripper(joint.get("name", "")):
            gripper_links |= _subtree(_link(joint, "child"), children)
    return tuple(
        joint.get("name", "") for joint in movable if _link(joint, "child") in gripper_links
    )


def movable_joints(path: Path) -> tuple[str, ...]:
    """Names of the URDF's movable (not fixed) joints, in document order; none if unparsable."""
    root = _root(path)
    return tuple(joint.get("name", "") for joint in _movable(root)) if root is not None else ()


def _root(path: Path) -> ET.Element | None:
    try:
        return ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return None


def _movable(root: ET.Element) -> list[ET.Element]:
    return [
        joint
        for joint in root.findall("joint")
        if joint.get("type", "fixed") != "fixed" and joint.get("name")
    ]


def _link(joint: ET.Element, tag: str) -> str:
    element = joint.find(tag)
    return element.get("link", "") if element is not None else ""


def _subtree(link: str, children: dict[str, list[str]]) -> set[str]:
    """`link` and every link below it (a malformed loop stops at links already seen)."""
    seen: set[str] = set()
    stack = [link]
    while stack:
        current = stack.pop()
        if current not in seen:
            seen.add(current)
            stack.extend(children.get(current, []))
    return seen
