"""The simulated robot and its joint controllers, stepped at the full simulation rate.

The plant is Pinocchio's articulated-body algorithm on the robot with the design's point masses,
``model.armature = n^2 I`` (reflected rotor inertia) and drivetrain friction as a joint torque:

    (D(q) + N^2 I) qdd + C(q, qd) qd + tau_g(q) = N tau_m - N tau_f(N qd),

integrated with semi-implicit Euler (``v += dt a``, then ``q += dt v``) at ``dt ~ 1 / rate``.

The references follow the transcription's zero-order hold: on interval k, ``[t_k, t_k+1)``, the
feed-forward motor torque is ``tau_m,k`` and the reference acceleration ``a_k``. ``v_ref`` and
``q_ref`` are integrated exactly from that piecewise-constant acceleration (``v_ref`` is then
linear and passes through every node speed; ``q_ref`` is piecewise quadratic), so the references
are kinematically consistent with each other and with the plant. They differ from the
optimiser's node positions by ``h (v_k - v_0) / 2``, the first-order error of semi-implicit
Euler, and end at the same point when the task starts at rest.

Control law, cascaded proportional loops per joint, gains in 1/s whatever the robot's size:

    v_cmd = v_ref(t) + K_p (q_ref(t) - q)
    tau_m = tau_ff(t) + K_v M_jj (v_cmd - v) / n

``M_jj`` is the diagonal of the joint-space inertia (armature included) at the reference node of
the current interval, so ``K_v M_jj (v_cmd - v)`` is a joint torque and ``K_v`` the velocity
loop's bandwidth. The command is clipped to the peak torque ``|tau_m| <= 3 tau_nom`` and then into
the voltage envelope ``|tau_m + K_m^2 w_m| <= tau_stall`` (the envelope wins where they disagree:
at high speed the back-EMF leaves no headroom for the current limit).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from codesign.errors import TaskError
from codesign.model.actuation import (
    PEAK_TORQUE_FACTOR,
    ActuatorParameters,
    friction_torque,
    reflected_inertia,
)
from codesign.model.robot import RobotModel
from codesign.ocp.evaluation import CostWeights
from codesign.ocp.results import TaskTrajectory
from codesign.simulation.settings import SimulationSettings

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "Plant",
    "Reference",
    "build_plant",
    "integrate",
    "plant_model",
    "reference_inverse_dynamics",
    "step_references",
]


@dataclass(frozen=True, slots=True, eq=False)
class Plant:
    """What every task of one simulation shares; picklable (so is a `pin.Model`)."""

    robot: RobotModel
    model: pin.Model
    """From `plant_model`."""
    drive: ActuatorParameters
    """Every joint's parameters stacked into arrays of shape (nv,)."""
    weights: CostWeights
    settings: SimulationSettings
    friction_smoothing: float


@dataclass(frozen=True, slots=True, eq=False)
class Reference:
    """References at every step i = 0..S (S = number of steps)."""

    q: FloatArray
    """shape (S + 1, nv)."""
    v: FloatArray
    """shape (S, nv)."""
    tau_ff: FloatArray
    """shape (S, nv)."""
    gain: FloatArray
    """K_v M_jj / n, motor N·m per joint rad/s, shape (S, nv)."""


def plant_model(
    robot: RobotModel, actuators: Sequence[ActuatorParameters], payload_mass: float
) -> pin.Model:
    """The simulated robot: design point masses, payload and reflected rotor inertia."""
    if len(actuators) != robot.nv:
        raise TaskError(
            f"{len(actuators)} actuators for a robot with {robot.nv} joints",
            hint="pass one actuator per joint",
        )
    masses = [float(act.motor_mass + act.gearhead_mass) for act in actuators]
    model = robot.model_with_masses(masses, payload_mass)
    model.armature = np.array([float(reflected_inertia(act)) for act in actuators])
    return model


def build_plant(
    robot: RobotModel,
    actuators: Sequence[ActuatorParameters],
    payload_mass: float,
    weights: CostWeights,
    settings: SimulationSettings,
    friction_smoothing: float,
) -> Plant:
    """Check the settings and stack the actuators into one plant for every task.

    Raises:
        TaskError: a setting is invalid, or the actuators do not match the robot's joints.
    """
    settings.validate()
    if not (np.isfinite(friction_smoothing) and friction_smoothing > 0.0):
        raise TaskError(
            f"friction_smoothing must be > 0 rad/s, got {friction_smoothing}",
            hint="use the solve's transcription.friction_smoothing",
        )
    drive = ActuatorParameters(
        **{
            item.name: np.array([float(getattr(act, item.name)) for act in actuators])
            for item in fields(ActuatorParameters)
        }
    )
    model = plant_model(robot, actuators, payload_mass)
    return Plant(robot, model, drive, weights, settings, float(friction_smoothing))


def step_references(plant: Plant, trajectory: TaskTrajectory, steps: int) -> Reference:
    """Zero-order-hold references of `trajectory` sampled at every one of `steps` steps."""
    a, duration = trajectory.a, trajectory.duration
    intervals = a.shape[0]
    h = duration / intervals
    v_nodes = np.vstack([trajectory.v[0], trajectory.v[0] + h * np.cumsum(a, axis=0)])
    q_steps = h * v_nodes[:-1] + 0.5 * h**2 * a
    q_nodes = np.vstack([trajectory.q[0], trajectory.q[0] + np.cumsum(q_steps, axis=0)])
    index = np.arange(steps + 1)
    k = np.minimum(index * intervals // steps, intervals - 1)
    s = (index * (duration / steps) - k * h)[:, None]
    q_ref = q_nodes[k] + s * v_nodes[k] + 0.5 * s**2 * a[k]
    v_ref = v_nodes[k[:-1]] + s[:-1] * a[k[:-1]]
    data = plant.model.createData()
    inertia = np.array(
        [np.diag(pin.crba(plant.model, data, q_nodes[j])) for j in range(intervals)]
    )  # crba includes model.armature
    gain = plant.settings.velocity_gain * inertia / plant.drive.gear_ratio
    return Reference(q=q_ref, v=v_ref, tau_ff=trajectory.tau_m[k[:-1]], gain=gain[k[:-1]])


def integrate(
    plant: Plant, reference: Reference, initial_state: FloatArray, dt: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Run the closed loop from [q, v] = `initial_state` (shape (2 nv,)) with step `dt` in s.

    Returns:
        q and v, shape (S + 1, nv); the demanded and the applied (clipped) tau_m, shape (S, nv).
    """
    model, drive, nv = plant.model, plant.drive, plant.model.nv
    data, aba, smoothing = model.createData(), pin.aba, plant.friction_smoothing
    steps = reference.tau_ff.shape[0]
    q_hist, v_hist = np.empty((steps + 1, nv)), np.empty((steps + 1, nv))
    demand, applied = np.empty((steps, nv)), np.empty((steps, nv))
    q, v = initial_state[:nv].copy(), initial_state[nv:].copy()
    q_hist[0], v_hist[0] = q, v
    kp = plant.settings.position_gain
    command = reference.v + kp * reference.q[:-1]  # v_cmd = command - K_p q
    ratio, k2 = drive.gear_ratio, drive.motor_constant**2
    peak, stall = PEAK_TORQUE_FACTOR * drive.nominal_torque, drive.stall_torque
    low_peak, low_stall = -peak, -stall
    tau, w, bound, scratch = np.empty(nv), np.empty(nv), np.empty(nv), np.empty(nv)
    rows = zip(command, reference.gain, reference.tau_ff, demand, applied, strict=True)
    for i, (target, gain, feed_forward, demanded, clipped) in enumerate(rows, start=1):
        np.multiply(q, -kp, out=tau)
        tau += target
        tau -= v
        tau *= gain
        tau += feed_forward
        demanded[:] = tau
        np.multiply(v, ratio, out=w)
        np.minimum(tau, peak, out=tau)
        np.maximum(tau, low_peak, out=tau)
        np.multiply(w, k2, out=scratch)  # K_m^2 w_m; the voltage envelope is clipped last
        np.subtract(stall, scratch, out=bound)
        np.minimum(tau, bound, out=tau)
        np.subtract(low_stall, scratch, out=bound)
        np.maximum(tau, bound, out=tau)
        clipped[:] = tau
        np.subtract(tau, friction_torque(drive, w, smoothing), out=scratch)
        scratch *= ratio
        np.multiply(aba(model, data, q, v, scratch), dt, out=scratch)
        v += scratch
        np.multiply(v, dt, out=scratch)
        q += scratch
        q_hist[i], v_hist[i] = q, v
    return q_hist, v_hist, demand, applied


def reference_inverse_dynamics(
    plant: Plant, trajectory: TaskTrajectory, reference: Reference
) -> FloatArray:
    """The motor torque that makes the plant follow `reference` exactly, at every step.

    ``(RNEA(q_ref, v_ref, a) + N^2 I a) / N + tau_f(N v_ref)`` with the zero-order-hold
    acceleration of `trajectory` (Pinocchio's RNEA includes ``model.armature``). Fed forward in
    place of the optimiser's torques it leaves the controller nothing to correct, so the gap
    between the two is the optimiser's own discretisation error. Shape (S, nv), N·m.
    """
    steps = reference.tau_ff.shape[0]
    intervals = trajectory.a.shape[0]
    k = np.minimum(np.arange(steps) * intervals // steps, intervals - 1)
    acceleration = trajectory.a[k]
    data, ratio = plant.model.createData(), plant.drive.gear_ratio
    torque = np.empty_like(reference.tau_ff)
    for i in range(steps):
        joint = pin.rnea(plant.model, data, reference.q[i], reference.v[i], acceleration[i])
        speed = ratio * reference.v[i]
        torque[i] = joint / ratio + friction_torque(plant.drive, speed, plant.friction_smoothing)
    return torque
