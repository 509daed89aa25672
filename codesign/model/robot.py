"""URDF loading and kinematics: the robot as Pinocchio's numeric model.

A `RobotModel` is loaded once and never changes. It knows the actuated joints (all revolute, one
coordinate each), their limits, where each joint's motor mass sits (its actuator anchor) and where
the payload sits. Point masses for a candidate design are added to a *copy* of the numeric model
(`model_with_masses`), which is what the simulation and the checks against the symbolic dynamics
use.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from codesign.errors import RobotModelError
from codesign.model.bundled import resolve_robot_source
from codesign.model.grippers import gripper_joints, looks_like_gripper, movable_joints
from codesign.model.urdf_check import check_urdf

REVOLUTE_JOINT_TYPES = frozenset(
    {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
)
# Continuous joints arrive from `check_urdf` as revolute joints with limits this wide.
UNBOUNDED_LIMIT = 1.0e3
FRAMES_SHOWN = 8
"""How many candidate frames an error message names before it says how many more there are."""


@dataclass(frozen=True, slots=True, eq=False)
class FrameAnchor:
    """A point rigidly attached to one joint's body."""

    name: str
    parent_joint: int
    """Pinocchio joint index whose body carries the point (0 = the fixed base)."""
    translation: npt.NDArray[np.float64]
    """Position in that joint's frame, m, shape (3,)."""


@dataclass(frozen=True, slots=True, eq=False)
class RobotModel:
    """An immutable fixed-base robot with revolute joints, ready for co-design."""

    name: str
    source: Path
    joint_names: tuple[str, ...]
    q_min: npt.NDArray[np.float64]
    """Lower joint limits, rad, shape (nv,); -inf for continuous joints."""
    q_max: npt.NDArray[np.float64]
    """Upper joint limits, rad, shape (nv,); +inf for continuous joints."""
    v_max: npt.NDArray[np.float64]
    """Joint speed limits from the URDF, rad/s, shape (nv,)."""
    actuator_anchors: tuple[FrameAnchor, ...]
    """Where each joint's motor (and gearhead) mass sits, one per joint."""
    payload_anchor: FrameAnchor
    structural_mass: float
    """Mass of all links in the URDF, kg (no actuators, no payload)."""
    warnings: tuple[str, ...]
    model: pin.Model
    """Pinocchio's numeric model without actuator or payload masses."""
    locked_joints: tuple[str, ...] = ()
    """Joints frozen at zero (asked for, or found by `lock_grippers`), in tree order."""

    @property
    def nv(self) -> int:
        """Number of actuated joints."""
        return len(self.joint_names)

    @property
    def limited_joints(self) -> npt.NDArray[np.int64]:
        """Indices of the joints with finite position limits, shape (<= nv,).

        The one definition both transcriptions bound positions by: a continuous joint has no
        position bound at all (no variable bound, no normalised bound row).
        """
        finite = np.isfinite(self.q_min) & np.isfinite(self.q_max)
        return np.flatnonzero(finite).astype(np.int64)

    @property
    def gravity(self) -> npt.NDArray[np.float64]:
        """Gravity acceleration in the base frame, m/s^2, shape (3,)."""
        return np.array(self.model.gravity.linear, dtype=float)

    def model_with_masses(self, motor_masses: npt.ArrayLike, payload_mass: float) -> pin.Model:
        """Copy of the numeric model with point masses at actuator anchors and the payload.

        Args:
            motor_masses: Mass at each joint's actuator anchor, kg, shape (nv,).
            payload_mass: Mass at the payload anchor, kg.
        """
        masses = np.asarray(motor_masses, dtype=float).reshape(self.nv)
        model = self.model.copy()
        for anchor, mass in zip(self.actuator_anchors, masses, strict=True):
            _add_point_mass(model, anchor, float(mass))
        _add_point_mass(model, self.payload_anchor, float(payload_mass))
        return model

    def gravity_torques(
        self, configurations: npt.ArrayLike, motor_masses: npt.ArrayLike, payload_mass: float
    ) -> npt.NDArray[np.float64]:
        """Joint torques that hold each configuration against gravity, N m, shape (K, nv).

        Args:
            configurations: Joint positions, rad, shape (K, nv).
            motor_masses: Mass at each joint's actuator anchor, kg, shape (nv,).
            payload_mass: Mass at the payload anchor, kg.
        """
        model = self.model_with_masses(motor_masses, payload_mass)
        data = model.createData()
        q_all = np.asarray(configurations, dtype=float).reshape(-1, self.nv)
        return np.array(
            [pin.computeGeneralizedGravity(model, data, q) for q in q_all], dtype=float
        ).reshape(-1, self.nv)

    def payload_position(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Position of the payload in the base frame, m, shape (3,)."""
        data = self.model.createData()
        pin.forwardKinematics(self.model, data, np.asarray(q, dtype=float).reshape(self.nv))
        placement = data.oMi[self.payload_anchor.parent_joint]
        return np.asarray(placement.act(self.payload_anchor.translation), dtype=float)

    def within_limits(self, q: npt.ArrayLike, tolerance: float = 1e-9) -> bool:
        """Whether a configuration lies inside the joint limits."""
        q_array = np.asarray(q, dtype=float)
        return bool(
            np.all(q_array >= self.q_min - tolerance) and np.all(q_array <= self.q_max + tolerance)
        )


def load_robot(
    source: str | Path,
    *,
    actuator_frames: Mapping[str, str] | None = None,
    payload_frame: str | None = None,
    locked_joints: Collection[str] | None = None,
    lock_grippers: bool = False,
) -> RobotModel:
    """Load a fixed-base URDF whose actuated joints are revolute or continuous.

    Args:
        source: A bundled example name (see `bundled_robot_names`) or a URDF path.
        actuator_frames: Frame holding each joint's motor mass, by joint name. A joint not named
            here uses a frame called `<joint>_actuator` if the URDF has one, else its own origin
            on its parent body (where a motor's stator sits).
        payload_frame: Frame holding the payload mass; default `payload`.
        locked_joints: Joints to freeze at zero (e.g. a gripper's prismatic fingers).
        lock_grippers: Also freeze every joint `codesign.model.grippers.gripper_joints` finds.
    """
    path = resolve_robot_source(source)
    report = check_urdf(path, locked_joints=_joints_to_lock(path, locked_joints, lock_grippers))
    model = _build_model(path, report.xml_text)
    _check_joint_types(path, model)
    joint_names = tuple(model.names[i] for i in range(1, model.njoints))
    anchors = tuple(
        _actuator_anchor(path, model, name, (actuator_frames or {}).get(name))
        for name in joint_names
    )
    payload = _frame_anchor(path, model, payload_frame or "payload", "load_robot.payload_frame")
    q_min, q_max = _position_limits(model, report.continuous_joints, joint_names)
    return RobotModel(
        name=model.name or path.stem,
        source=path,
        joint_names=joint_names,
        q_min=q_min,
        q_max=q_max,
        v_max=np.array(model.velocityLimit, dtype=float),
        actuator_anchors=anchors,
        payload_anchor=payload,
        structural_mass=float(report.structural_mass),
        warnings=(*report.warnings, *_gripper_warnings(joint_names)),
        model=model,
        locked_joints=report.locked_joints,
    )


def payload_frame_candidates(
    source: str | Path,
    *,
    locked_joints: Collection[str] | None = None,
    lock_grippers: bool = False,
) -> tuple[str, ...]:
    """The links of a URDF that can hold the payload, leaf links first (see `frame_candidates`).

    Needs no payload frame, so it works when `load_robot` fails for want of one.
    """
    path = resolve_robot_source(source)
    report = check_urdf(path, locked_joints=_joints_to_lock(path, locked_joints, lock_grippers))
    return frame_candidates(_build_model(path, report.xml_text))


def frame_candidates(model: pin.Model) -> tuple[str, ...]:
    """Link (body) frames of the model: leaf links first, deepest first, then the others.

    A payload sits at the end of a chain, so the moving links nothing hangs from come first,
    the ones with the most joints between them and the base first (a tool flange before a
    camera mount); the other links follow in the model's order.
    """
    leaves = leaf_frames(model)
    others = [
        frame.name
        for frame in model.frames
        if frame.type == pin.FrameType.BODY and frame.name not in leaves
    ]
    return (*leaves, *others)


def leaf_frames(model: pin.Model) -> tuple[str, ...]:
    """Moving link (body) frames nothing hangs from, the most joints from the base first."""
    parents = {int(frame.parentFrame) for frame in model.frames}
    leaves = [
        (_joint_depth(model, int(frame.parentJoint)), index)
        for index, frame in enumerate(model.frames)
        if frame.type == pin.FrameType.BODY
        and index not in parents
        and frame.parentJoint != 0  # a link on the base never moves
    ]
    return tuple(model.frames[index].name for _, index in sorted(leaves, key=lambda x: -x[0]))


def _joint_depth(model: pin.Model, joint: int) -> int:
    depth = 0
    while joint != 0:
        joint, depth = int(model.parents[joint]), depth + 1
    return depth


def _joints_to_lock(
    path: Path, locked_joints: Collection[str] | None, lock_grippers: bool
) -> tuple[str, ...]:
    locked = tuple(locked_joints or ())
    if not lock_grippers:
        return locked
    grippers = tuple(name for name in gripper_joints(path) if name not in locked)
    movable = set(movable_joints(path))
    if grippers and movable <= {*locked, *grippers}:
        raise RobotModelError(
            f"{path}: load_robot.lock_grippers = True would lock every movable joint (all their "
            "names read like a gripper's), leaving nothing to size",
            hint="set load_robot.lock_grippers = False",
        )
    return locked + grippers


def _gripper_warnings(joint_names: tuple[str, ...]) -> tuple[str, ...]:
    """Advice to lock the joints whose names read like a gripper's; none when every joint
    does (a finger robot such as finger_edu: locking them would leave nothing to size)."""
    grippers = [name for name in joint_names if looks_like_gripper(name)]
    if not grippers or len(grippers) == len(joint_names):
        return ()
    names = ", ".join(grippers)
    return (f"{names}: looks like a gripper joint; set load_robot.lock_grippers = True to lock it",)


def _build_model(path: Path, xml_text: str) -> pin.Model:
    """Pinocchio's model of the checked XML (locked joints are already fixed in it)."""
    try:
        return pin.buildModelFromXML(xml_text)
    except (RuntimeError, ValueError) as error:
        raise RobotModelError(
            f"{path}: Pinocchio could not build the model ({error})",
            hint="check the URDF against the URDF specification",
        ) from None


def _check_joint_types(path: Path, model: pin.Model) -> None:
    if model.njoints <= 1:
        raise RobotModelError(
            f"{path}: no actuated joints", hint="the robot needs revolute or continuous joints"
        )
    for index in range(1, model.njoints):
        kind = model.joints[index].shortname()
        if kind not in REVOLUTE_JOINT_TYPES or model.joints[index].nq != 1:
            raise RobotModelError(
                f"{path}: joint {model.names[index]!r} is {kind}; only revolute joints work",
                hint=_lock_hint(model.names[index]),
            )


def _lock_hint(joint_name: str) -> str:
    """What to write in the session to lock a joint the method cannot size."""
    if looks_like_gripper(joint_name):
        return (
            f"set load_robot.lock_grippers = True, or add {joint_name!r} to "
            "load_robot.locked_joints"
        )
    return f"add {joint_name!r} to load_robot.locked_joints"


def _frame_anchor(path: Path, model: pin.Model, frame_name: str, field: str) -> FrameAnchor:
    if not model.existFrame(frame_name):
        raise RobotModelError(
            f"{path}: no frame named {frame_name!r} (asked for by {field}); "
            f"links, leaf links first: {_shortened(frame_candidates(model))}",
            hint=f"set {field} to one of those links, or add a link of that name to the URDF",
        )
    frame = _pick_frame(model, frame_name)
    return FrameAnchor(
        name=frame_name,
        parent_joint=int(frame.parentJoint),
        translation=np.array(frame.placement.translation, dtype=float),
    )


def _shortened(names: tuple[str, ...]) -> str:
    shown = ", ".join(names[:FRAMES_SHOWN])
    more = len(names) - FRAMES_SHOWN
    return f"{shown} and {more} more" if more > 0 else shown


def _pick_frame(model: pin.Model, frame_name: str) -> pin.Frame:
    """The frame of that name; a link's BODY frame wins over a same-named joint frame."""
    matches = [frame for frame in model.frames if frame.name == frame_name]
    bodies = [frame for frame in matches if frame.type == pin.FrameType.BODY]
    return (bodies or matches)[0]


def _actuator_anchor(
    path: Path, model: pin.Model, joint_name: str, frame_name: str | None
) -> FrameAnchor:
    if frame_name is not None:
        return _frame_anchor(path, model, frame_name, f"load_robot.actuator_frames.{joint_name}")
    default_name = f"{joint_name}_actuator"
    if model.existFrame(default_name):
        return _frame_anchor(path, model, default_name, "the actuator frame convention")
    joint_id = model.getJointId(joint_name)
    return FrameAnchor(
        name=f"{joint_name} (joint origin)",
        parent_joint=int(model.parents[joint_id]),
        translation=np.array(model.jointPlacements[joint_id].translation, dtype=float),
    )


def _position_limits(
    model: pin.Model, continuous: Collection[str], joint_names: tuple[str, ...]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    q_min = np.array(model.lowerPositionLimit, dtype=float)
    q_max = np.array(model.upperPositionLimit, dtype=float)
    for index, name in enumerate(joint_names):
        if name in continuous or q_max[index] >= UNBOUNDED_LIMIT:
            q_min[index], q_max[index] = -np.inf, np.inf
    return q_min, q_max


def _add_point_mass(model: pin.Model, anchor: FrameAnchor, mass: float) -> None:
    if mass == 0.0:
        return
    point = pin.Inertia(mass, anchor.translation, np.zeros((3, 3)))
    model.inertias[anchor.parent_joint] = model.inertias[anchor.parent_joint] + point
