"""What a new URDF needs before it can be co-designed: the limb to size and the joints to lock.

`survey_robot` reads a vendor's URDF as it stands and decides what `codesign-tui new` writes
into a session: the payload frame (a leaf link, preferring a tool flange over a finger), the
gripper joints (`codesign.model.grippers`), joints of a type the method cannot size (a
prismatic torso lift), and every joint that does not move the payload (a mobile base's wheels,
a head, a second arm), all locked. A robot with a free base is refused by `check_urdf`.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import pinocchio as pin

from codesign.errors import RobotModelError
from codesign.model.bundled import resolve_robot_source
from codesign.model.grippers import gripper_joints, looks_like_gripper
from codesign.model.robot import leaf_frames
from codesign.model.urdf_check import SUPPORTED_TYPES, check_urdf

TOOL_WORDS = ("payload", "tcp", "tool", "flange", "eef", "end_effector", "ee_link")
"""Leaf-link names that read like the point a payload is carried at, preferred in this order."""


@dataclass(frozen=True, slots=True)
class RobotSurvey:
    """A URDF's limb to co-design, and what to lock around it."""

    path: Path
    robot_name: str
    payload_frame: str
    payload_candidates: tuple[str, ...]
    """Leaf links, the most joints from the base first (the payload frame among them)."""
    gripper_joints: tuple[str, ...]
    """Joints `robot.lock_grippers = true` locks."""
    unsupported_joints: tuple[str, ...]
    """Movable joints of a type the method cannot size (prismatic), to lock."""
    off_limb_joints: tuple[str, ...]
    """Actuated joints that do not move the payload frame, to lock."""
    actuated_joints: tuple[str, ...]
    """The joints left to size, in Pinocchio's order."""
    warnings: tuple[str, ...]

    @property
    def locked_joints(self) -> tuple[str, ...]:
        """Joints to list in `robot.locked_joints` (the grippers go by `lock_grippers`)."""
        return (*self.unsupported_joints, *self.off_limb_joints)


def survey_robot(source: str | Path) -> RobotSurvey:
    """Choose the payload frame and the joints to lock for a URDF nobody has set up yet.

    Raises:
        RobotModelError: The URDF is invalid, has a free base (floating joint, legs), or has
            no joint left to size.
    """
    path = resolve_robot_source(source)
    grippers = gripper_joints(path)
    unsupported = tuple(name for name in _unsupported_joints(path) if name not in grippers)
    report = check_urdf(path, locked_joints=(*grippers, *unsupported))
    model = pin.buildModelFromXML(report.xml_text)
    leaves = leaf_frames(model)
    if not leaves:
        raise RobotModelError(
            f"{path}: no moving link to carry a payload", hint="the robot needs a moving link"
        )
    payload = _off_the_fingers(model, choose_payload_frame(leaves), grippers)
    limb = _joints_moving(model, payload)
    actuated = tuple(model.names[index] for index in range(1, model.njoints))
    return RobotSurvey(
        path=path,
        robot_name=report.robot_name,
        payload_frame=payload,
        payload_candidates=leaves,
        gripper_joints=grippers,
        unsupported_joints=unsupported,
        off_limb_joints=tuple(name for name in actuated if name not in limb),
        actuated_joints=tuple(name for name in actuated if name in limb),
        warnings=report.warnings,
    )


def choose_payload_frame(leaves: tuple[str, ...]) -> str:
    """The leaf link to carry the payload: a tool-like name, else the deepest non-finger leaf."""
    for word in TOOL_WORDS:  # "l_gripper_tool_frame" is a tool point, not a finger
        named = [leaf for leaf in leaves if word in leaf.lower()]
        if named:
            return named[0]
    plain = [leaf for leaf in leaves if not looks_like_gripper(leaf)]
    return (plain or list(leaves))[0]


def _off_the_fingers(model: pin.Model, frame_name: str, grippers: tuple[str, ...]) -> str:
    """The link a locked finger `frame_name` hangs from, past every locked gripper joint (the
    gripper's body carries the payload, not one jaw); `frame_name` when it is no finger."""
    frame = model.frames[model.getFrameId(frame_name, pin.FrameType.BODY)]
    while frame.parentFrame != 0:
        joint = model.frames[int(frame.parentFrame)]  # a locked joint is a fixed-joint frame
        if joint.name not in grippers or joint.parentFrame == 0:
            break
        frame = model.frames[int(joint.parentFrame)]
    return str(frame.name) if frame.type == pin.FrameType.BODY else frame_name


def _unsupported_joints(path: Path) -> tuple[str, ...]:
    """Movable joints the method cannot size and may lock (floating ones are refused)."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return ()  # check_urdf reports what is wrong with the file
    lockable = SUPPORTED_TYPES | {"floating", "planar"}
    return tuple(
        joint.get("name", "")
        for joint in root.findall("joint")  # not a <transmission>'s <joint>
        if joint.get("type") not in lockable and joint.get("name")
    )


def _joints_moving(model: pin.Model, frame_name: str) -> set[str]:
    """Names of the joints between the base and the frame `frame_name`."""
    joint = int(model.frames[model.getFrameId(frame_name, pin.FrameType.BODY)].parentJoint)
    names: set[str] = set()
    while joint != 0:
        names.add(model.names[joint])
        joint = int(model.parents[joint])
    return names
