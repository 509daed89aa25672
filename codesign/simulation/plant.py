"""The simulated robot and its joint controllers, stepped at the full simulation rate.

The plant is Pinocchio's articulated-body algorithm on the robot with the design's point masses,
``model.armature = n^2 I`` (reflected rotor inertia) and drivetrain friction as a joint torque:

    (D(q) + N^2 I) qdd + C(q, qd) qd + tau_g(q) = N tau_m - N tau_f(N qd),

integrated with semi-implicit Euler (``v += dt a``, then ``q += dt v``) at ``dt ~ 1 / rate``.

With a load-dependent gear loss (the `efficiency` friction model) the drive equation is the
optimiser's, ``N tau_m - N tau_f(N qd) = N^2 I qdd + G(D(q) qdd + C qd + tau_g)``
(`codesign.model.actuation.gear_output_drive`), implicit in qdd because the loss depends on the
torque the gear transmits. Each step solves it by Newton's method, from the step before's
acceleration (the first step from the lossless one), with Jacobian ``N^2 I + diag(G') D(q)``
(`_gear_loss_accelerations`), to a residual below `GEAR_LOSS_TOLERANCE`.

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

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from codesign.errors import TaskError
from codesign.model.actuation import (
    PEAK_TORQUE_FACTOR,
    ActuatorParameters,
    friction_torque,
    friction_torque_signed,
    gear_loss_factors,
    gear_output_drive,
    gear_output_drive_signed,
    gear_output_drive_slope_signed,
    reflected_inertia,
    stacked_actuators,
)
from codesign.model.robot import RobotModel
from codesign.ocp.results import TaskTrajectory
from codesign.ocp.setup import CostWeights
from codesign.simulation.settings import SimulationSettings

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "Plant",
    "Reference",
    "build_plant",
    "integrate",
    "integrate_tasks",
    "plant_model",
    "reference_inverse_dynamics",
    "step_references",
]

GEAR_LOSS_TOLERANCE = 1e-9
"""Joint torque residual, N m, at which the implicit gear-loss step stops iterating."""
GEAR_LOSS_ITERATIONS = 8
"""Most Newton iterations per step (one is typical at 10 kHz from the step before)."""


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
    gear_loss: bool = False
    """The drives have a load-dependent gear loss (the implicit step)."""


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
            hint="use the solve's Transcription.friction_smoothing",
        )
    drive = stacked_actuators(actuators)
    model = plant_model(robot, actuators, payload_mass)
    gear_loss = bool(np.any(drive.gear_efficiency != 1.0))
    return Plant(robot, model, drive, weights, settings, float(friction_smoothing), gear_loss)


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
    return integrate_tasks(plant, [reference], [initial_state], [dt])[0]


CANCEL_CHECK_STEPS = 500
"""`integrate_tasks` looks at its cancel this often: 0.05 s of a 10 kHz simulation, 0.2-0.3 s of
wall time at about 0.44 ms per step (arm3, gear-loss model), so a stop in the simulate stage
ends its units within the 2 s a stop may take; the check (an Event's is_set) costs microseconds.
"""


def integrate_tasks(
    plant: Plant,
    references: Sequence[Reference],
    initial_states: Sequence[FloatArray],
    dts: Sequence[float],
    cancel: Callable[[], bool] | None = None,
) -> list[tuple[FloatArray, FloatArray, FloatArray, FloatArray]] | None:
    """`integrate` for several tasks on one plant, stepped together; None once `cancel`
    (polled every `CANCEL_CHECK_STEPS` steps) says so.

    The control law's array operations run once per step on every task still running (tasks
    ordered by step count, so the running ones are a leading block): in Python each operation
    costs about a microsecond whatever the array's size, so stepping the tasks together costs
    little more than stepping one. Only the articulated-body algorithm runs task by task. Each
    task gets exactly the operations it would get alone.
    """
    model, drive, nv = plant.model, plant.drive, plant.model.nv
    count = len(references)
    order = sorted(range(count), key=lambda j: -references[j].tau_ff.shape[0])
    steps = np.array([references[j].tau_ff.shape[0] for j in order])
    kp = plant.settings.position_gain
    command = np.zeros((steps[0], count, nv))  # v_cmd = command - K_p q, per step and task
    gain, feed_forward = np.zeros_like(command), np.zeros_like(command)
    for row, j in enumerate(order):
        reference = references[j]
        command[: steps[row], row] = reference.v + kp * reference.q[:-1]
        gain[: steps[row], row] = reference.gain
        feed_forward[: steps[row], row] = reference.tau_ff
    state = np.array([initial_states[j] for j in order], dtype=float).reshape(count, 2 * nv)
    q, v = state[:, :nv].copy(), state[:, nv:].copy()
    dt = np.array([float(dts[j]) for j in order])[:, None]
    q_hist, v_hist = np.empty((steps[0] + 1, count, nv)), np.empty((steps[0] + 1, count, nv))
    demand, applied = np.empty_like(command), np.empty_like(command)
    q_hist[0], v_hist[0] = q, v
    ratio, k2 = drive.gear_ratio, drive.motor_constant**2
    peak, stall = PEAK_TORQUE_FACTOR * drive.nominal_torque, drive.stall_torque
    low_peak, low_stall = -peak, -stall
    data, aba, smoothing = model.createData(), pin.aba, plant.friction_smoothing
    tau, w, bound, scratch = (np.empty((count, nv)) for _ in range(4))
    previous = np.empty((count, nv))  # each task's last acceleration: the next Newton start
    implicit = _ImplicitStep(plant, count) if plant.gear_loss else None
    running = np.searchsorted(-steps, -np.arange(1, steps[0] + 1), side="right")
    for i, n in enumerate(running, start=1):
        if cancel is not None and i % CANCEL_CHECK_STEPS == 0 and cancel():
            return None
        qn, vn, t, wn, b, sn, h = q[:n], v[:n], tau[:n], w[:n], bound[:n], scratch[:n], dt[:n]
        np.multiply(qn, -kp, out=t)
        t += command[i - 1, :n]
        t -= vn
        t *= gain[i - 1, :n]
        t += feed_forward[i - 1, :n]
        demand[i - 1, :n] = t
        np.multiply(vn, ratio, out=wn)
        np.minimum(t, peak, out=t)
        np.maximum(t, low_peak, out=t)
        np.multiply(wn, k2, out=sn)  # K_m^2 w_m; the voltage envelope is clipped last
        np.subtract(stall, sn, out=b)
        np.minimum(t, b, out=t)
        np.subtract(low_stall, sn, out=b)
        np.maximum(t, b, out=t)
        applied[i - 1, :n] = t
        sign = np.tanh(wn / smoothing)  # once per step: the friction's and the gear loss's
        np.subtract(t, friction_torque_signed(drive, wn, sign), out=sn)
        sn *= ratio
        if implicit is not None:  # each task gets the Newton steps it gets alone
            start = previous[:n] if i > 1 else None
            acceleration = implicit.accelerations(data, qn, vn, sign, sn, start)
            previous[:n] = acceleration
        else:
            acceleration = np.array([aba(model, data, q[j], v[j], sn[j]) for j in range(n)])
        np.multiply(acceleration, h, out=sn)
        vn += sn
        np.multiply(vn, h, out=sn)
        qn += sn
        q_hist[i, :n], v_hist[i, :n] = qn, vn
    outputs: list = [None] * count
    for row, j in enumerate(order):
        last = steps[row]
        outputs[j] = tuple(
            np.ascontiguousarray(trace[: last + extra, row])
            for trace, extra in ((q_hist, 1), (v_hist, 1), (demand, 0), (applied, 0))
        )
    return outputs


def reference_inverse_dynamics(
    plant: Plant, trajectory: TaskTrajectory, reference: Reference
) -> FloatArray:
    """The motor torque that makes the plant follow `reference` exactly, at every step.

    ``(RNEA(q_ref, v_ref, a) + N^2 I a) / N + tau_f(N v_ref)`` (with a load-dependent gear
    loss, the rigid-body part passes through `gear_output_drive`) with the zero-order-hold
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
        if plant.gear_loss:  # the gear carries the rigid-body part, with its load-dependent loss
            reflected = plant.model.armature * acceleration[i]
            joint = reflected + gear_output_drive(
                plant.drive, joint - reflected, speed, plant.friction_smoothing
            )
        torque[i] = joint / ratio + friction_torque(plant.drive, speed, plant.friction_smoothing)
    return torque


class _ImplicitStep:
    """qdd of every task (rows), solving ``N^2 I qdd + G(D qdd + h) = drive_torque`` by Newton.

    `drive_torque` is N (tau_m - tau_f), joint side, N m; h = C qd + tau_g; G and G' per joint
    from `gear_output_drive`. Starts from `start` (each task's acceleration of the step before:
    at 10 kHz it is close, so most steps need one iteration) or, without it, from the lossless
    solution. Pinocchio runs task by task; the Newton iterations run on all tasks at once, each
    task leaving as soon as its own residual is below `GEAR_LOSS_TOLERANCE`, so it gets the
    same steps as when stepped alone. What does not change between steps is worked out once
    (the loss factors, the armature's diagonal matrix, the buffers Pinocchio's results are
    copied into), and the smoothed sign of the motor speed comes from the caller, which needs
    it for the friction too. Why it is shaped so, with the timings of each step:
    docs/decisions.md, "The implicit gear-loss step".
    """

    def __init__(self, plant: Plant, count: int) -> None:
        self.model, nv = plant.model, plant.model.nv
        self.c1, self.c2 = gear_loss_factors(plant.drive.gear_efficiency)
        self.armature = self.model.armature
        self.reflected = np.diag(self.armature)
        self.lower = np.tril_indices(nv, -1)
        self.inertia, self.bias = np.empty((count, nv, nv)), np.empty((count, nv))

    def accelerations(
        self,
        data: pin.Data,
        q: FloatArray,
        v: FloatArray,
        speed_sign: FloatArray,
        drive_torque: FloatArray,
        start: FloatArray | None = None,
    ) -> FloatArray:
        """qdd, shape (tasks, nv), of the first len(q) tasks; `speed_sign` = tanh(w_m / s)."""
        model, armature, count = self.model, self.armature, q.shape[0]
        inertia, bias = self.inertia[:count], self.bias[:count]
        for j in range(count):
            inertia[j] = pin.crba(model, data, q[j])
        # crba fills the upper triangle and adds the armature (N^2 I): symmetrised, that is the
        # lossless drive's mass matrix; less the armature, the rigid body's D.
        rows, cols = self.lower
        inertia[:, rows, cols] = inertia[:, cols, rows]
        for j in range(count):
            bias[j] = pin.nle(model, data, q[j], v[j])
        if start is None:
            # The lossless solution, as ABA would give it, from the two terms already at hand.
            acceleration = np.linalg.solve(inertia, (drive_torque - bias)[:, :, None])[:, :, 0]
        else:
            acceleration = start.copy()
        inertia -= self.reflected
        c1, c2 = self.c1, self.c2
        active = np.arange(count)
        for _ in range(GEAR_LOSS_ITERATIONS):
            output = (inertia[active] * acceleration[active, None, :]).sum(axis=2) + bias[active]
            sign = speed_sign[active]
            residual = (
                armature * acceleration[active]
                + gear_output_drive_signed(c1, c2, output, sign)
                - drive_torque[active]
            )
            going = np.max(np.abs(residual), axis=1) >= GEAR_LOSS_TOLERANCE
            if not going.any():
                break
            active, output, sign, residual = (
                active[going],
                output[going],
                sign[going],
                residual[going],
            )
            slope = gear_output_drive_slope_signed(c1, c2, output, sign)
            jacobian = self.reflected + slope[:, :, None] * inertia[active]
            acceleration[active] -= np.linalg.solve(jacobian, residual[:, :, None])[:, :, 0]
        return acceleration
