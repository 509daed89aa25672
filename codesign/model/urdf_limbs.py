"""Legged robots: found in a URDF so they are refused, never solved as if they were arms.

A quadruped's or humanoid's URDF has no joint to the world: the loader that simulates it adds a
free-flyer root joint. Read as it stands it looks like a fixed-base robot whose body is bolted
down and whose legs are arms; a co-design of that answers the wrong question, and its simulation
disagrees with it. Two or more legs are recognised by their joint and link names: an unlocked
movable joint is a leg joint when its name, or its child link's, holds one of `LEG_WORDS` as a
word ("FL_HAA", "lf_thigh_joint", "leg_left_2_joint"), and the robot is legged when its leg
joints lie on more than one branch of the tree. One leg alone (a test rig) is an arm.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Collection
from dataclasses import dataclass

LEG_WORDS = frozenset(
    {"leg", "legs", "hip", "knee", "ankle", "foot", "feet", "thigh", "calf", "shank", "shin"}
    | {"toe", "paw", "sole", "haa", "hfe", "kfe"}
)
"""Words naming leg parts; `haa`, `hfe` and `kfe` are the hip and knee joints of ANYmal and
Solo (hip abduction-adduction, hip and knee flexion-extension)."""
_WORD = re.compile(r"[A-Z]?[a-z]+|[A-Z]+(?![a-z])")


@dataclass(frozen=True, slots=True)
class Legs:
    """The legs found: the first movable joint of each, and the joints to lock to keep one."""

    first_joints: tuple[str, ...]
    """The topmost leg joint of each leg, in tree order."""
    lock_to_keep_first: tuple[str, ...]
    """Every movable joint off the first leg's branch, in tree order."""


def name_words(name: str) -> set[str]:
    """Lower-case words of a name, split at non-letters and camel case ("FL_HipJoint")."""
    return {word.lower() for word in _WORD.findall(name)}


def find_legs(order: list[ET.Element], locked: Collection[str]) -> Legs | None:
    """The legs of the tree whose joints are `order` (parents before children), if two or more.

    Args:
        order: Every joint, depth-first from the root link.
        locked: Joints frozen at zero: they move nothing, so they make no leg.
    """
    movable = [j for j in order if j.get("type") != "fixed" and j.get("name", "") not in locked]
    parent_of = {_link(joint, "child"): joint for joint in order}
    leg_joints = [joint for joint in movable if _is_leg_joint(joint)]
    tops = [j for j in leg_joints if not any(_above(o, j, parent_of) for o in leg_joints)]
    if len(tops) < 2:
        return None
    first = tops[0]
    keep = {id(j) for j in movable if _above(first, j, parent_of) or _above(j, first, parent_of)}
    keep.add(id(first))
    return Legs(
        first_joints=tuple(j.get("name", "") for j in tops),
        lock_to_keep_first=tuple(j.get("name", "") for j in movable if id(j) not in keep),
    )


def _is_leg_joint(joint: ET.Element) -> bool:
    words = name_words(joint.get("name", "")) | name_words(_link(joint, "child"))
    return not words.isdisjoint(LEG_WORDS)


def _above(upper: ET.Element, lower: ET.Element, parent_of: dict[str, ET.Element]) -> bool:
    """Whether joint `upper` lies on the path from the root to joint `lower` (excluding it)."""
    current = parent_of.get(_link(lower, "parent"))
    while current is not None:
        if current is upper:
            return True
        current = parent_of.get(_link(current, "parent"))
    return False


def _link(joint: ET.Element, tag: str) -> str:
    el = joint.find(tag)
    return el.get("link", "") if el is not None else ""
