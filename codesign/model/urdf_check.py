"""Validate a URDF before Pinocchio sees it, and normalise it for the method.

Pinocchio's URDF parser answers every malformed file with one message that names no line or
element, and silently accepts some invalid ones (a negative mass, lower limit above upper, a zero
joint axis, a link with two parents). `check_urdf` reads the file with the standard library only
(`codesign.model.urdf_reader`), checks each element and the kinematic tree
(`codesign.model.urdf_tree`) for what the product relies on, and raises `RobotModelError` with one
line such as ``arm.urdf:42: <joint name="elbow">: <limit> attribute lower="abc" is not a finite
number``.

A file that passes comes back as a `UrdfReport` whose `xml_text` is what to hand to Pinocchio:
continuous joints rewritten as revolute (so every actuated joint has nq = nv = 1) and locked joints
rewritten as fixed (locked at their zero position).

Vendors' files, read as their authors meant them:
- Inertia (`codesign.model.urdf_inertia`): a non-numeric value, or a negative principal moment on
  a link that moves, is an error. A negative moment that is rounding noise (within 1e-6 of the
  link's largest), or any non-PSD inertia on a link welded to the root (it never moves), is
  clipped to PSD with a warning naming the link. A broken triangle inequality I1 + I2 >= I3, or a
  nearly singular inertia on a moving body with mass, is a warning.
- `velocity="0"` or `effort="0"` in a <limit> is read as "not given" (a common export default)
  with a warning: no URDF speed limit (selection bounds each joint's speed by its motor's
  rating), and the effort is never used (the method sizes the torque). A revolute <limit> that
  is all zeros is an error asking for the range: it was never filled in.
- A robot with a free base is refused in one line: a floating or planar joint, or two or more
  legs (`codesign.model.urdf_limbs`), with the joints to lock to design one limb.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path

from codesign.model.grippers import looks_like_gripper
from codesign.model.urdf_inertia import INERTIA_KEYS, check_inertia
from codesign.model.urdf_limbs import find_legs
from codesign.model.urdf_reader import UrdfChecker, element_name, read_urdf
from codesign.model.urdf_tree import tree_order

ACTUATED_TYPES = frozenset({"revolute", "continuous"})
"""Joint types that carry an actuator (one degree of freedom each)."""
SUPPORTED_TYPES = ACTUATED_TYPES | {"fixed"}
FLOATING_TYPES = frozenset({"floating", "planar"})
CONTINUOUS_RANGE = 1.0e4
"""Half-range in rad of the revolute joint that replaces a continuous one."""
UNBOUNDED_RATE = 1.0e9
"""Velocity (rad/s) and effort (N·m) written for a continuous joint that has no <limit>."""

_UNITS = {"lower": "rad", "upper": "rad", "velocity": "rad/s", "effort": "N·m"}
_LIMIT_HINT = 'add <limit lower="..." upper="..." velocity="..." effort="..."/>, in rad, rad/s, N·m'


@dataclass(frozen=True, slots=True)
class UrdfReport:
    """A URDF that passed validation, normalised for Pinocchio."""

    path: Path
    robot_name: str
    xml_text: str
    """The normalised URDF to hand to Pinocchio (continuous -> revolute, locked -> fixed)."""
    actuated_joints: tuple[str, ...]
    """Revolute and continuous joints in Pinocchio's order: depth-first from the root link,
    sibling joints sorted by name (urdfdom keeps joints in a name-sorted map, not in document
    order)."""
    continuous_joints: frozenset[str]
    locked_joints: tuple[str, ...]
    """Joints the caller asked to lock, in tree order; they are fixed in `xml_text`."""
    link_masses: dict[str, float]
    """Mass in kg of every link in document order (0 for a link without <inertial>)."""
    structural_mass: float
    """Sum of `link_masses` in kg, including the root link (which never moves)."""
    warnings: tuple[str, ...]


def check_urdf(path: Path, *, locked_joints: Collection[str] | None = None) -> UrdfReport:
    """Validate the URDF at `path` and normalise it for Pinocchio.

    Args:
        path: The URDF file.
        locked_joints: Joints to lock at their zero position (rewritten as fixed). They may be of
            any type, e.g. a gripper's prismatic fingers.

    Returns:
        The report, with the normalised XML and the actuated joints in Pinocchio's order.

    Raises:
        RobotModelError: The file is missing, malformed, or outside what the method supports.
            The message is one line naming the file, line, element and attribute at fault.
    """
    path = Path(path)
    root, lines = read_urdf(path)
    checker = UrdfChecker(path, root, lines)
    locked = frozenset(locked_joints or ())
    links, joints = _check_elements(checker, locked)
    checker.raise_first()
    root_link, order = tree_order(checker, list(joints.values()))
    _refuse_legs(checker, order, locked)
    static = _welded_to_root(root_link, order, locked)
    for name, link in links.items():
        _check_link_inertia(checker, link, static=name in static)
        if link.find("inertial") is None and name != root_link:  # the root's mass never matters
            checker.warn(link, None, "no <inertial>: treated as massless")
    checker.raise_first()
    actuated = tuple(
        name
        for name in map(element_name, order)
        if name not in locked and _is_actuated(joints[name])
    )
    if not actuated:
        checker.error(root, None, "no actuated (revolute or continuous) joint", "nothing to size")
        checker.raise_first()
    continuous = frozenset(n for n in actuated if joints[n].get("type") == "continuous")
    masses = {name: _mass(link) for name, link in links.items()}
    _normalise(joints, locked)
    return UrdfReport(
        path=path,
        robot_name=root.get("name", ""),
        xml_text=ET.tostring(root, encoding="unicode"),
        actuated_joints=actuated,
        continuous_joints=continuous,
        locked_joints=tuple(name for name in map(element_name, order) if name in locked),
        link_masses=masses,
        structural_mass=math.fsum(masses.values()),
        warnings=tuple(checker.warnings),
    )


def _refuse_legs(checker: UrdfChecker, order: list[ET.Element], locked: frozenset[str]) -> None:
    """Raise for a legged robot (two or more legs): it has a free base, not a fixed one."""
    legs = find_legs(order, locked)
    if legs is None:
        return
    tops = ", ".join(legs.first_joints)
    text = (
        f"looks like a legged, floating-base robot (legs from joints {tops}); "
        "the method designs fixed-base arms only"
    )
    locks = ", ".join(f'"{name}"' for name in legs.lock_to_keep_first)
    hint = (
        "fix a base link, or design one limb by locking the rest: "
        f"load_robot.locked_joints = [{locks}]"
    )
    checker.error(checker.root, None, text, hint)
    checker.raise_first()


def _welded_to_root(root_link: str, order: list[ET.Element], locked: frozenset[str]) -> set[str]:
    """The root link and every link joined to it by fixed or locked joints only (never moves)."""
    static = {root_link}
    for joint in order:  # parents before children
        parent, child = (_joint_link(joint, tag) for tag in ("parent", "child"))
        if parent in static and (joint.get("type") == "fixed" or element_name(joint) in locked):
            static.add(child)
    return static


def _joint_link(joint: ET.Element, tag: str) -> str:
    el = joint.find(tag)
    return el.get("link", "") if el is not None else ""


def _check_link_inertia(checker: UrdfChecker, link: ET.Element, *, static: bool) -> None:
    """Check (and if harmless, repair) a link's inertia; its numbers are already valid."""
    mass_el, inertia_el = link.find("inertial/mass"), link.find("inertial/inertia")
    if mass_el is not None and inertia_el is not None:
        check_inertia(checker, link, inertia_el, float(mass_el.get("value", "0")), static=static)


def _is_actuated(joint: ET.Element) -> bool:
    return joint.get("type") in ACTUATED_TYPES


def _check_elements(
    checker: UrdfChecker, locked: frozenset[str]
) -> tuple[dict[str, ET.Element], dict[str, ET.Element]]:
    """Check the robot, its links and joints one by one; return links and joints by name."""
    root = checker.root
    if not root.get("name"):
        checker.error(root, None, "<robot> has no name attribute", 'add name="..."')
    links, joints = _unique(checker, "link"), _unique(checker, "joint")
    for name in sorted(locked - joints.keys()):
        known = ", ".join(joints) or "none"
        checker.error(root, None, f"locked joint {name!r} is not in the file", f"joints: {known}")
    for link in links.values():
        _check_link(checker, link)
    for name, joint in joints.items():
        _check_joint(checker, joint, links, locked=name in locked)
    return links, joints


def _unique(checker: UrdfChecker, tag: str) -> dict[str, ET.Element]:
    """The top-level `tag` elements by name, recording missing and duplicate names."""
    found: dict[str, ET.Element] = {}
    for el in checker.root.findall(tag):
        name = el.get("name")
        if not name:
            checker.error(el, None, f"<{tag}> has no name attribute", 'add name="..."')
        elif name in found:
            text = f"duplicate {tag} name (first defined at line {checker.lines[found[name]]})"
            checker.error(el, None, text, f"give every {tag} a unique name")
        else:
            found[name] = el
    return found


def _mass(link: ET.Element) -> float:
    """The (already validated) mass of `link` in kg, 0 if it has none."""
    mass_el = link.find("inertial/mass")
    return float(mass_el.get("value", "0")) if mass_el is not None else 0.0


def _check_link(checker: UrdfChecker, link: ET.Element) -> None:
    """Check a link's origins, mass and inertia."""
    for origin in link.iter("origin"):
        _check_origin(checker, link, origin)
    inertial = link.find("inertial")
    if inertial is None:
        return
    mass_el, inertia_el = inertial.find("mass"), inertial.find("inertia")
    if mass_el is None:
        checker.error(link, inertial, "<inertial> has no <mass>", 'add <mass value="..."/> in kg')
        return
    mass = checker.number(link, mass_el, "value")
    if mass is not None and mass < 0:
        text = f'<mass> attribute value="{mass_el.get("value")}" is negative'
        checker.error(link, mass_el, text, "masses are in kg and must be >= 0")
    if inertia_el is None:
        hint = "add <inertia ixx ixy ixz iyy iyz izz/> in kg·m²"
        checker.error(link, inertial, "<inertial> has no <inertia>", hint)
    else:
        for key in INERTIA_KEYS:
            checker.number(link, inertia_el, key)


def _check_origin(checker: UrdfChecker, owner: ET.Element, origin: ET.Element) -> None:
    checker.vector(owner, origin, "xyz")
    checker.vector(owner, origin, "rpy")


def _check_joint(
    checker: UrdfChecker, joint: ET.Element, links: dict[str, ET.Element], *, locked: bool
) -> None:
    """Check a joint's type, links, origin and, if actuated, its axis and limits."""
    jtype = joint.get("type")
    if jtype is None:
        checker.error(joint, None, "<joint> has no type attribute", 'add type="revolute" etc.')
    elif jtype in FLOATING_TYPES and not locked:
        hint = 'fix the base link: make this joint type="fixed", or remove it and its world link'
        text = f'type="{jtype}" gives the robot a free base: fixed-base robots only'
        checker.error(joint, None, text, hint)
    elif jtype not in SUPPORTED_TYPES and not locked:
        text = f'type="{jtype}" is not supported (only revolute, continuous, fixed)'
        checker.error(joint, None, text, _lock_hint(element_name(joint)))
    for tag in ("parent", "child"):
        el = joint.find(tag)
        if el is None or not el.get("link"):
            checker.error(joint, el, f'has no <{tag} link="..."/>', f"add a <{tag}> element")
        elif el.get("link") not in links:
            text = f'<{tag}> attribute link="{el.get("link")}" names no link'
            checker.error(joint, el, text, "define that <link> or fix the name")
    for origin in joint.findall("origin"):
        _check_origin(checker, joint, origin)
    if jtype in ACTUATED_TYPES and not locked:
        _check_axis(checker, joint)
        _check_limit(checker, joint, jtype)


def _lock_hint(joint_name: str) -> str:
    """How to lock a joint the method cannot size: by session key, or by editing the URDF."""
    if looks_like_gripper(joint_name):
        return (
            "it looks like a gripper joint: set load_robot.lock_grippers = True, or make it fixed"
        )
    return f'add "{joint_name}" to load_robot.locked_joints, or make it fixed'


def _check_axis(checker: UrdfChecker, joint: ET.Element) -> None:
    """Check the axis (URDF default: 1 0 0); normalise it in place if it is not unit length."""
    axis = joint.find("axis")
    xyz = checker.vector(joint, axis, "xyz") if axis is not None else None
    if axis is None or xyz is None:
        return
    norm = math.hypot(*xyz)
    if norm < 1e-9:
        text = f'<axis> attribute xyz="{axis.get("xyz")}" is a zero vector'
        checker.error(joint, axis, text, 'give the rotation axis, e.g. xyz="0 0 1"')
    elif abs(norm - 1.0) > 1e-6:
        checker.warn(joint, axis, f'<axis> xyz="{axis.get("xyz")}" is not unit: normalised')
        axis.set("xyz", " ".join(f"{v / norm:.17g}" for v in xyz))


def _check_limit(checker: UrdfChecker, joint: ET.Element, jtype: str) -> None:
    limit = joint.find("limit")
    if limit is None:
        if jtype == "revolute":
            checker.error(joint, None, "revolute joint has no <limit>", _LIMIT_HINT)
        else:
            text = f"continuous joint has no <limit>: velocity and effort set to {UNBOUNDED_RATE:g}"
            checker.warn(joint, None, text)
        return
    keys = (
        ("lower", "upper", "velocity", "effort") if jtype == "revolute" else ("velocity", "effort")
    )
    values = {key: checker.number(joint, limit, key) for key in keys}
    lower, upper = values.get("lower"), values.get("upper")
    if lower is not None and upper is not None and lower > upper:
        text = (
            f'<limit> attribute lower="{limit.get("lower")}" is above upper="{limit.get("upper")}"'
        )
        checker.error(joint, limit, text, "lower must not exceed upper, in rad")
    elif lower == upper == values["velocity"] == 0.0:
        text = "<limit> is all zeros (lower = upper = velocity = 0): the range was never given"
        hint = 'write lower="..." upper="..." in rad, make the joint type="continuous", or lock it'
        checker.error(joint, limit, text, hint)
        return
    elif lower is not None and lower == upper:
        checker.warn(joint, limit, "<limit> lower == upper: the joint cannot move")
    for key in ("velocity", "effort"):
        if (value := values[key]) is None:
            continue
        if value < 0:
            text = f'<limit> attribute {key}="{limit.get(key)}" is negative'
            checker.error(joint, limit, text, f"give the {key} limit in {_UNITS[key]}, > 0")
        elif value == 0:
            checker.warn(joint, limit, _not_given(key))
            limit.set(key, f"{UNBOUNDED_RATE:g}")


def _not_given(key: str) -> str:
    """The warning for a zero velocity or effort limit, read as "not given"."""
    if key == "velocity":
        return (
            '<limit> velocity="0" read as not given: no URDF speed limit, each motor\'s rated '
            'speed bounds the joint in selection (write velocity="..." in rad/s to bound it)'
        )
    return '<limit> effort="0" read as not given: unused, the co-design sizes the joint torque'


def _normalise(joints: dict[str, ET.Element], locked: frozenset[str]) -> None:
    """Rewrite locked joints as fixed and continuous joints as wide-range revolute ones."""
    for name, joint in joints.items():
        if name in locked:
            joint.set("type", "fixed")
        elif joint.get("type") == "continuous":
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                rate = f"{UNBOUNDED_RATE:g}"
                limit = ET.SubElement(joint, "limit", velocity=rate, effort=rate)
            limit.set("lower", f"{-CONTINUOUS_RANGE:g}")
            limit.set("upper", f"{CONTINUOUS_RANGE:g}")
