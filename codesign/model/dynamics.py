"""Symbolic inverse dynamics: a Recursive Newton-Euler written in CasADi over the numeric model.

The PyPI wheel of Pinocchio has no CasADi bindings, so this module is the one place where spatial
algebra is written by hand. It follows Pinocchio's conventions exactly (spatial vectors stacked as
(linear, angular), quantities expressed in each joint's local frame, the base accelerating against
gravity), so `rigid_body_torque` must equal `pin.rnea` on the model with the same point masses
added numerically; the tests check it to 1e-9.

Motor masses are decision variables in co-design. A point mass m at c on a body adds m times a
constant spatial inertia to that body, so each body's inertia is numeric + sum(m_k * unit_k): the
rigid-body torques are affine in the masses, which keeps the expression graph small.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import numpy.typing as npt
import pinocchio as pin

from codesign.model.robot import RobotModel


@dataclass(frozen=True, slots=True)
class _Motion:
    linear: ca.SX
    angular: ca.SX


def _skew(c: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    return np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])


def spatial_inertia_matrix(
    mass: float, com: npt.NDArray[np.float64], inertia_at_com: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """6x6 spatial inertia in Pinocchio's (linear, angular) ordering, about the frame origin."""
    c_cross = _skew(com)
    top = np.hstack([mass * np.eye(3), -mass * c_cross])
    bottom = np.hstack([mass * c_cross, inertia_at_com - mass * c_cross @ c_cross])
    return np.vstack([top, bottom])


def _body_inertias(robot: RobotModel, anchor_masses: ca.SX, payload_mass: ca.SX) -> list[ca.SX]:
    """Spatial inertia of each joint's body, numeric part plus the symbolic point masses."""
    model = robot.model
    bodies = [
        ca.SX(spatial_inertia_matrix(inertia.mass, inertia.lever, inertia.inertia))
        for inertia in model.inertias
    ]
    point_masses = [*zip(robot.actuator_anchors, ca.vertsplit(anchor_masses), strict=True)]
    point_masses.append((robot.payload_anchor, payload_mass))
    for anchor, mass in point_masses:
        unit = spatial_inertia_matrix(1.0, anchor.translation, np.zeros((3, 3)))
        bodies[anchor.parent_joint] = bodies[anchor.parent_joint] + mass * ca.SX(unit)
    return bodies


def _joint_axis(model: pin.Model, index: int) -> npt.NDArray[np.float64]:
    joint = model.joints[index]
    joint_data = joint.createData()
    joint.calc(joint_data, np.zeros(1), np.zeros(1))
    return np.asarray(joint_data.S, dtype=float).reshape(6)[3:]


def _rotation_about(axis: npt.NDArray[np.float64], angle: ca.SX) -> ca.SX:
    """Rodrigues' formula; zero entries of an aligned axis simplify away in SX."""
    k = ca.SX(_skew(axis))
    return ca.SX.eye(3) + ca.sin(angle) * k + (1.0 - ca.cos(angle)) * (k @ k)


def _motion_cross(v: _Motion, m: _Motion) -> _Motion:
    return _Motion(
        ca.cross(v.angular, m.linear) + ca.cross(v.linear, m.angular),
        ca.cross(v.angular, m.angular),
    )


def _to_child(rotation: ca.SX, translation: ca.SX, m: _Motion) -> _Motion:
    """Express a parent-frame motion in the child frame (Pinocchio's `actInv`)."""
    return _Motion(
        rotation.T @ (m.linear - ca.cross(translation, m.angular)), rotation.T @ m.angular
    )


def rigid_body_torque(
    robot: RobotModel, q: ca.SX, v: ca.SX, a: ca.SX, anchor_masses: ca.SX, payload_mass: ca.SX
) -> ca.SX:
    """Joint torques of the rigid-body dynamics with point masses, N·m, shape (nv, 1).

    Args:
        robot: The robot (numeric model and anchors).
        q, v, a: Joint positions (rad), speeds (rad/s) and accelerations (rad/s^2), shape (nv,).
        anchor_masses: Mass at each actuator anchor (motor + gearhead), kg, shape (nv,).
        payload_mass: Mass at the payload anchor, kg.
    """
    model = robot.model
    inertias = _body_inertias(robot, anchor_masses, payload_mass)
    zero = ca.SX.zeros(3, 1)
    velocities = [_Motion(zero, zero)]
    accelerations = [_Motion(ca.SX(-np.asarray(model.gravity.linear)), zero)]
    frames: list[tuple[ca.SX, ca.SX]] = [(ca.SX.eye(3), zero)]
    forces: list[ca.SX] = [ca.SX.zeros(6, 1)]
    axes: list[npt.NDArray[np.float64]] = [np.zeros(3)]
    for i in range(1, model.njoints):
        parent, placement, axis = model.parents[i], model.jointPlacements[i], _joint_axis(model, i)
        rotation = ca.SX(placement.rotation) @ _rotation_about(axis, q[i - 1])
        translation = ca.SX(placement.translation)
        joint_motion = _Motion(zero, ca.SX(axis) * v[i - 1])
        vel = _to_child(rotation, translation, velocities[parent])
        vel = _Motion(vel.linear, vel.angular + joint_motion.angular)
        acc = _to_child(rotation, translation, accelerations[parent])
        bias = _motion_cross(vel, joint_motion)
        acc = _Motion(acc.linear + bias.linear, acc.angular + ca.SX(axis) * a[i - 1] + bias.angular)
        momentum = inertias[i] @ ca.vertcat(vel.linear, vel.angular)
        force = inertias[i] @ ca.vertcat(acc.linear, acc.angular) + ca.vertcat(
            ca.cross(vel.angular, momentum[:3]),
            ca.cross(vel.angular, momentum[3:]) + ca.cross(vel.linear, momentum[:3]),
        )
        velocities.append(vel)
        accelerations.append(acc)
        frames.append((rotation, translation))
        forces.append(force)
        axes.append(axis)
    return _backward_pass(model, frames, forces, axes)


def _backward_pass(
    model: pin.Model,
    frames: list[tuple[ca.SX, ca.SX]],
    forces: list[ca.SX],
    axes: list[npt.NDArray[np.float64]],
) -> ca.SX:
    tau = [ca.SX(0.0)] * (model.njoints - 1)
    for i in range(model.njoints - 1, 0, -1):
        tau[i - 1] = ca.dot(ca.SX(axes[i]), forces[i][3:])
        rotation, translation = frames[i]
        linear = rotation @ forces[i][:3]
        angular = rotation @ forces[i][3:] + ca.cross(translation, linear)
        forces[model.parents[i]] = forces[model.parents[i]] + ca.vertcat(linear, angular)
    return ca.vertcat(*tau)


def inverse_dynamics_function(robot: RobotModel) -> ca.Function:
    """`casadi.Function` tau = f(q, v, a, anchor_masses, payload_mass), all SX, expanded."""
    n = robot.nv
    q, v, a = ca.SX.sym("q", n), ca.SX.sym("v", n), ca.SX.sym("a", n)
    masses, payload = ca.SX.sym("anchor_masses", n), ca.SX.sym("payload_mass")
    tau = rigid_body_torque(robot, q, v, a, masses, payload)
    return ca.Function(
        "rigid_body_torque",
        [q, v, a, masses, payload],
        [tau],
        ["q", "v", "a", "anchor_masses", "payload_mass"],
        ["tau"],
    )


def payload_position_expression(robot: RobotModel, q: ca.SX) -> ca.SX:
    """Payload position in the base frame, m, shape (3, 1), as a function of q (rad)."""
    model = robot.model
    chain = [robot.payload_anchor.parent_joint]
    while chain[-1] != 0:
        chain.append(int(model.parents[chain[-1]]))
    position = ca.SX(robot.payload_anchor.translation)
    for joint in chain[:-1]:  # from the payload's body down to the base
        placement = model.jointPlacements[joint]
        rotation = ca.SX(placement.rotation) @ _rotation_about(
            _joint_axis(model, joint), q[joint - 1]
        )
        position = ca.SX(placement.translation) + rotation @ position
    return position


def payload_position_function(robot: RobotModel) -> ca.Function:
    """`casadi.Function` p = f(q): payload position, m."""
    q = ca.SX.sym("q", robot.nv)
    return ca.Function("payload_position", [q], [payload_position_expression(robot, q)])
