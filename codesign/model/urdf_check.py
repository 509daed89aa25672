"""Validate a URDF before Pinocchio sees it, and normalise it for the method.

Pinocchio's URDF parser answers every malformed file with one message that names no line or
element, and silently accepts some invalid ones (a negative mass, lower limit above upper, a zero
joint axis, a link with two parents). `check_urdf` reads the file with the standard library only,
checks what the product relies on and raises `RobotModelError` with one line such as
``arm.urdf:42: <joint name="elbow">: <limit> attribute lower="abc" is not a finite number``.

A file that passes comes back as a `UrdfReport` whose `xml_text` is what to hand to Pinocchio:
continuous joints rewritten as revolute (so every actuated joint has nq = nv = 1) and locked joints
rewritten as fixed (locked at their zero position).

Inertia policy: a non-numeric value or a negative principal moment (the matrix is not positive
semi-definite) is an error. Principal moments that break the triangle inequality I1 + I2 >= I3,
or a nearly singular inertia on a body with mass, are warnings: CAD exports of real robots often
carry them and the dynamics stay well posed.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Collection, Iterator
from dataclasses import dataclass
from pathlib import Path
from xml.parsers import expat

from codesign.errors import RobotModelError
from codesign.model.grippers import looks_like_gripper

ACTUATED_TYPES = frozenset({"revolute", "continuous"})
"""Joint types that carry an actuator (one degree of freedom each)."""
SUPPORTED_TYPES = ACTUATED_TYPES | {"fixed"}
FLOATING_TYPES = frozenset({"floating", "planar"})
CONTINUOUS_RANGE = 1.0e4
"""Half-range in rad of the revolute joint that replaces a continuous one."""
UNBOUNDED_RATE = 1.0e9
"""Velocity (rad/s) and effort (N·m) written for a continuous joint that has no <limit>."""
SMALL_INERTIA = 1.0e-9
"""Principal moment in kg·m² below which a body with mass gets a warning."""

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_UNITS = {"lower": "rad", "upper": "rad", "velocity": "rad/s", "effort": "N·m"}
_LIMIT_HINT = 'add <limit lower="..." upper="..." velocity="..." effort="..."/>, in rad, rad/s, N·m'
_TREE_HINT = "a URDF describes one tree: every link but the root has exactly one parent joint"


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


@dataclass(frozen=True, slots=True)
class _Issue:
    line: int
    message: str
    hint: str


class _Checker:
    """Collects errors and warnings about one parsed file."""

    def __init__(self, path: Path, root: ET.Element, lines: dict[ET.Element, int]) -> None:
        self.path, self.root, self.lines = path, root, lines
        self.errors: list[_Issue] = []
        self.warnings: list[str] = []

    def _where(self, owner: ET.Element, el: ET.Element | None) -> tuple[int, str]:
        line = self.lines.get(el if el is not None else owner, 0)
        return line, f"{self.path}:{line}: {_describe(owner)}"

    def error(self, owner: ET.Element, el: ET.Element | None, text: str, hint: str) -> None:
        """Record an error about `owner`, located at the line of `el` (or of `owner`)."""
        line, where = self._where(owner, el)
        self.errors.append(_Issue(line, f"{where}: {text}", hint))

    def warn(self, owner: ET.Element, el: ET.Element | None, text: str) -> None:
        self.warnings.append(f"{self._where(owner, el)[1]}: {text}")

    def raise_first(self) -> None:
        """Raise the earliest recorded error in the file, if there is one."""
        if not self.errors:
            return
        first = min(self.errors, key=lambda issue: issue.line)
        more = len(self.errors) - 1
        hint = first.hint + (f"; {more} more problem(s) in the file" if more else "")
        raise RobotModelError(first.message, hint=hint)

    def number(self, owner: ET.Element, el: ET.Element, attr: str) -> float | None:
        """The finite number in attribute `attr` of `el`, or None after recording an error."""
        raw = el.get(attr)
        if raw is None:
            self.error(owner, el, f"<{el.tag}> has no attribute {attr}", f'add {attr}="..."')
            return None
        value = float(raw) if _NUMBER.fullmatch(raw.strip()) else math.nan
        if math.isfinite(value):
            return value
        hint = "run xacro first" if "${" in raw else "write a plain decimal number"
        self.error(owner, el, f'<{el.tag}> attribute {attr}="{raw}" is not a finite number', hint)
        return None

    def vector(self, owner: ET.Element, el: ET.Element, attr: str) -> tuple[float, ...] | None:
        """Three finite numbers in attribute `attr` ((0, 0, 0) if absent), or None on error."""
        raw = el.get(attr, "0 0 0")
        parts = raw.split()
        bad = [p for p in parts if not _NUMBER.fullmatch(p) or not math.isfinite(float(p))]
        if len(parts) == 3 and not bad:
            return tuple(float(p) for p in parts)
        problem = f"non-numeric value {bad[0]!r}" if bad else f"{len(parts)} values, expected 3"
        hint = f'write {attr}="x y z" with three plain numbers'
        self.error(owner, el, f'<{el.tag}> attribute {attr}="{raw}" has {problem}', hint)
        return None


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
    root, lines = _parse(path, _read(path))
    checker = _Checker(path, root, lines)
    locked = frozenset(locked_joints or ())
    links, joints = _check_elements(checker, locked)
    checker.raise_first()
    root_link, order = _tree_order(checker, list(joints.values()))
    for link in (el for name, el in links.items() if name != root_link):
        if link.find("inertial") is None:  # the root link's mass never matters
            checker.warn(link, None, "no <inertial>: treated as massless")
    actuated = tuple(
        name for name in map(_name, order) if name not in locked and _is_actuated(joints[name])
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
        locked_joints=tuple(name for name in map(_name, order) if name in locked),
        link_masses=masses,
        structural_mass=math.fsum(masses.values()),
        warnings=tuple(checker.warnings),
    )


def _read(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except FileNotFoundError:
        hint = "check the robot path in the session spec"
        raise RobotModelError(f"robot file not found: {path}", hint=hint) from None
    except OSError as exc:
        hint = "check the path and its permissions"
        raise RobotModelError(f"cannot read robot file {path}: {exc.strerror}", hint=hint) from None


def _parse(path: Path, data: bytes) -> tuple[ET.Element, dict[ET.Element, int]]:
    """Parse a <robot> document with expat, remembering the line where each element starts."""
    builder = ET.TreeBuilder()
    lines: dict[ET.Element, int] = {}
    parser = expat.ParserCreate()

    def start(tag: str, attrs: dict[str, str]) -> None:
        lines[builder.start(tag, attrs)] = parser.CurrentLineNumber

    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    try:
        parser.Parse(data, True)
    except expat.ExpatError as exc:
        where = f"{path}:{exc.lineno}:{exc.offset + 1}"
        message = f"{where}: invalid XML: {expat.ErrorString(exc.code)}"
        raise RobotModelError(message, hint="fix the XML syntax at that position") from None
    root = builder.close()
    if root.tag != "robot":
        message = f"{path}:{lines[root]}: root element is <{root.tag}>, expected <robot>"
        hint = "is this a URDF file? SDF, MJCF and unexpanded xacro are not"
        raise RobotModelError(message, hint=hint)
    return root, lines


def _describe(el: ET.Element) -> str:
    name = el.get("name")
    return f'<{el.tag} name="{name}">' if name is not None else f"<{el.tag}>"


def _name(el: ET.Element) -> str:
    return el.get("name", "")


def _is_actuated(joint: ET.Element) -> bool:
    return joint.get("type") in ACTUATED_TYPES


def _check_elements(
    checker: _Checker, locked: frozenset[str]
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


def _unique(checker: _Checker, tag: str) -> dict[str, ET.Element]:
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


def _check_link(checker: _Checker, link: ET.Element) -> None:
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
    elif mass is not None:
        _check_inertia(checker, link, inertia_el, mass)


def _check_inertia(checker: _Checker, link: ET.Element, el: ET.Element, mass: float) -> None:
    values = [checker.number(link, el, key) for key in _INERTIA_KEYS]
    if any(v is None for v in values):
        return
    low, mid, high = _principal_moments(*(v or 0.0 for v in values))
    scale = max(abs(low), abs(high))
    shown = f"principal moments {low:.3g}, {mid:.3g}, {high:.3g} kg·m²"
    if low < -1e-6 * scale:
        hint = "ixy, ixz, iyz are matrix entries: check their signs and size"
        checker.error(link, el, f"<inertia> is not positive semi-definite ({shown})", hint)
    elif low + mid < high - 1e-4 * scale:
        text = f"<inertia> {shown} break the triangle inequality I1 + I2 >= I3 (not physical)"
        checker.warn(link, el, text)
    elif mass > 0 and low < SMALL_INERTIA:
        checker.warn(link, el, f"<inertia> is nearly singular ({shown}) for {mass:g} kg")


def _principal_moments(
    ixx: float, ixy: float, ixz: float, iyy: float, iyz: float, izz: float
) -> tuple[float, float, float]:
    """Eigenvalues, ascending, of a symmetric 3x3 matrix (closed form, Smith 1961)."""
    off = ixy * ixy + ixz * ixz + iyz * iyz
    if off == 0.0:
        a, b, c = sorted((ixx, iyy, izz))
        return a, b, c
    q = (ixx + iyy + izz) / 3.0
    p = math.sqrt(((ixx - q) ** 2 + (iyy - q) ** 2 + (izz - q) ** 2 + 2.0 * off) / 6.0)
    bxx, byy, bzz = ((v - q) / p for v in (ixx, iyy, izz))
    bxy, bxz, byz = (v / p for v in (ixy, ixz, iyz))
    det = bxx * (byy * bzz - byz * byz) - bxy * (bxy * bzz - byz * bxz)
    det += bxz * (bxy * byz - byy * bxz)
    phi = math.acos(max(-1.0, min(1.0, det / 2.0))) / 3.0
    high = q + 2.0 * p * math.cos(phi)
    low = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    return low, 3.0 * q - high - low, high


def _check_origin(checker: _Checker, owner: ET.Element, origin: ET.Element) -> None:
    checker.vector(owner, origin, "xyz")
    checker.vector(owner, origin, "rpy")


def _check_joint(
    checker: _Checker, joint: ET.Element, links: dict[str, ET.Element], *, locked: bool
) -> None:
    """Check a joint's type, links, origin and, if actuated, its axis and limits."""
    jtype = joint.get("type")
    if jtype is None:
        checker.error(joint, None, "<joint> has no type attribute", 'add type="revolute" etc.')
    elif jtype in FLOATING_TYPES and not locked:
        hint = "remove the floating/planar joint and its world link"
        checker.error(joint, None, f'type="{jtype}": fixed-base robots only', hint)
    elif jtype not in SUPPORTED_TYPES and not locked:
        text = f'type="{jtype}" is not supported (only revolute, continuous, fixed)'
        checker.error(joint, None, text, _lock_hint(_name(joint)))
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
        return "it looks like a gripper joint: set robot.lock_grippers = true, or make it fixed"
    return f'add "{joint_name}" to robot.locked_joints, or make it fixed'


def _check_axis(checker: _Checker, joint: ET.Element) -> None:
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


def _check_limit(checker: _Checker, joint: ET.Element, jtype: str) -> None:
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
    elif lower is not None and lower == upper:
        checker.warn(joint, limit, "<limit> lower == upper: the joint cannot move")
    for key in ("velocity", "effort"):
        if (value := values[key]) is not None and value <= 0:
            text = f'<limit> attribute {key}="{limit.get(key)}" is not positive'
            checker.error(joint, limit, text, f"give the {key} limit in {_UNITS[key]}, > 0")


def _tree_order(checker: _Checker, joints: list[ET.Element]) -> tuple[str, list[ET.Element]]:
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
            text += f'"{_name(first)}" (line {checker.lines[first]})'
            checker.error(joint, joint.find("child"), text, _TREE_HINT)
            checker.raise_first()
        parent_joint[child] = joint
        children.setdefault(_link_of(joint, "parent"), []).append(joint)
    link_els = {_name(el): el for el in checker.root.findall("link")}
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
        text = f"closes a kinematic loop ({' -> '.join(map(_name, [*loop, first]))})"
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
    return _name(joint).encode()


def _link_of(joint: ET.Element, tag: str) -> str:
    el = joint.find(tag)
    return el.get("link", "") if el is not None else ""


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
