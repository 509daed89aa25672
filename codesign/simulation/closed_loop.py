"""Closed-loop forward simulation of optimised trajectories at a high rate (paper Sec. IV-C).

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

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, fields

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from codesign.errors import TaskError
from codesign.model.actuation import (
    PEAK_TORQUE_FACTOR,
    ActuatorParameters,
    electrical_power,
    friction_torque,
    reflected_inertia,
)
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.evaluation import CostWeights
from codesign.ocp.results import SolveResult, TaskTrajectory
from codesign.parallel import WorkerPool, run_units

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class SimulationSettings:
    """Rate, controller gains and trace downsampling of the simulation check."""

    rate: float = 10000.0
    """Integration rate, Hz; each task's step is its duration over round(T * rate) steps."""
    position_gain: float = 40.0
    """Position loop gain K_p, 1/s."""
    velocity_gain: float = 400.0
    """Velocity loop gain K_v, 1/s (scaled by each joint's inertia)."""
    record_every: int = 10
    """Store every this many steps in the traces (the metrics use every step)."""

    def validate(self) -> None:
        """Raise TaskError for settings no simulation can use."""
        checks = {
            "rate must be > 0 Hz": self.rate > 0.0 and np.isfinite(self.rate),
            "position_gain must be >= 0 1/s": self.position_gain >= 0.0
            and np.isfinite(self.position_gain),
            "velocity_gain must be >= 0 1/s": self.velocity_gain >= 0.0
            and np.isfinite(self.velocity_gain),
            "record_every must be an integer >= 1": isinstance(self.record_every, int)
            and self.record_every >= 1,
        }
        for message, ok in checks.items():
            if not ok:
                raise TaskError(f"simulation.{message}, got {self}", hint="fix the settings")


@dataclass(frozen=True, slots=True, eq=False)
class TaskSimulation:
    """One task simulated in closed loop, against what the optimiser predicted for it.

    Traces hold K = ceil(round(T * rate) / record_every) samples: the state at the start of every
    `record_every`-th step and the motor torque applied over that step.
    """

    name: str
    duration: float
    """Simulated time, the task's final time T, s."""
    energy: float
    """Integral of sum_j max(P_j, 0) over the simulation, J."""
    predicted_energy: float
    """The optimiser's energy for the task, J."""
    cost: float
    """energy + w_t T + w_pos |p* - p(q(T))|^2 with the simulated q(T)."""
    predicted_cost: float
    position_error: float
    """Distance of the simulated payload from the target at T, m."""
    predicted_position_error: float
    """The optimiser's final payload distance from the target, m."""
    max_tracking_error: float
    """Largest |q_ref - q| over joints and steps, rad."""
    rms_tracking_error: float
    """Root mean square of q_ref - q over joints and steps, rad."""
    saturation_time: float
    """Time during which any joint's torque command was clipped, s."""
    timepts: FloatArray
    """Sample times, s, shape (K,)."""
    q: FloatArray
    """Joint positions, rad, shape (K, nv)."""
    q_ref: FloatArray
    """Reference joint positions, rad, shape (K, nv)."""
    v: FloatArray
    """Joint speeds, rad/s, shape (K, nv)."""
    tau_m: FloatArray
    """Applied (clipped) motor torques, N·m, shape (K, nv)."""
    motor_speed: FloatArray
    """Rotor speeds n v, rad/s, shape (K, nv)."""

    @property
    def energy_rel_error(self) -> float:
        """|energy - predicted_energy| / predicted_energy."""
        return _relative_error(self.energy, self.predicted_energy)

    @property
    def cost_rel_error(self) -> float:
        """|cost - predicted_cost| / predicted_cost."""
        return _relative_error(self.cost, self.predicted_cost)


@dataclass(frozen=True, slots=True, eq=False)
class SimulationReport:
    """Every task of a result simulated, with the spread of simulated vs predicted numbers."""

    tasks: tuple[TaskSimulation, ...]
    energy_rel_error_median: float
    energy_rel_error_max: float
    cost_rel_error_median: float
    cost_rel_error_max: float
    wall_time: float
    """Whole simulation including worker start-up, s."""
    settings: SimulationSettings = field(default_factory=SimulationSettings)


@dataclass(frozen=True, slots=True, eq=False)
class _Plant:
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
class _Job:
    """One task's work unit."""

    plant: _Plant
    trajectory: TaskTrajectory
    target: FloatArray
    initial_state: FloatArray
    """Plant start [q, v], shape (2 nv,)."""


@dataclass(frozen=True, slots=True, eq=False)
class _Reference:
    """References at every step i = 0..S (S = number of steps)."""

    q: FloatArray
    """shape (S + 1, nv)."""
    v: FloatArray
    """shape (S, nv)."""
    tau_ff: FloatArray
    """shape (S, nv)."""
    gain: FloatArray
    """K_v M_jj / n, motor N·m per joint rad/s, shape (S, nv)."""


def simulate_result(
    robot: RobotModel,
    result: SolveResult,
    tasks: Sequence[TaskSpec],
    *,
    payload_mass: float,
    weights: CostWeights,
    settings: SimulationSettings | None = None,
    friction_smoothing: float = 1.0,
    workers: int | None = None,
    pool: WorkerPool | None = None,
) -> SimulationReport:
    """Simulate every task of `result` in closed loop and compare with the optimiser.

    Args:
        robot: The robot the result was solved for.
        result: Its trajectories and numeric actuators.
        tasks: The tasks in the order of `result.tasks` (their targets are used).
        payload_mass: kg, as in the solve.
        weights: Terminal cost weights, as in the solve.
        settings: Rate, gains and downsampling; default `SimulationSettings()`.
        friction_smoothing: Motor speed over which Coulomb friction's sign is smoothed, rad/s;
            use the solve's `Transcription.friction_smoothing`.
        workers: Worker processes; None = one per core, 1 = in this process.
        pool: The run's worker pool (its workers win over `workers`); None opens one.

    Raises:
        TaskError: the tasks do not match the result, or a setting is invalid.
    """
    started = time.perf_counter()
    settings = settings or SimulationSettings()
    if len(tasks) != len(result.tasks) or not tasks:
        raise TaskError(
            f"{len(tasks)} tasks given for a result with {len(result.tasks)} trajectories",
            hint="pass the task list the result was solved for",
        )
    plant = _plant(robot, result.actuators, payload_mass, weights, settings, friction_smoothing)
    units = [
        (_Job(plant, trajectory, np.asarray(task.target, dtype=float), _start(trajectory)),)
        for trajectory, task in zip(result.tasks, tasks, strict=True)
    ]
    outcomes = run_units(_run_job, units, workers=workers, pool=pool)
    simulations = tuple(sim for sim in outcomes if sim is not None)
    energy = [sim.energy_rel_error for sim in simulations]
    cost = [sim.cost_rel_error for sim in simulations]
    return SimulationReport(
        tasks=simulations,
        energy_rel_error_median=float(np.median(energy)),
        energy_rel_error_max=float(np.max(energy)),
        cost_rel_error_median=float(np.median(cost)),
        cost_rel_error_max=float(np.max(cost)),
        wall_time=time.perf_counter() - started,
        settings=settings,
    )


def simulate_trajectory(
    robot: RobotModel,
    trajectory: TaskTrajectory,
    actuators: Sequence[ActuatorParameters],
    task: TaskSpec,
    *,
    payload_mass: float,
    weights: CostWeights,
    settings: SimulationSettings | None = None,
    friction_smoothing: float = 1.0,
    initial_state: npt.ArrayLike | None = None,
) -> TaskSimulation:
    """Simulate one task's trajectory in this process.

    Args:
        robot: The robot.
        trajectory: The optimised (or evaluated) trajectory: references and feed-forward.
        actuators: Numeric actuator parameters per joint.
        task: The task (its target is used).
        payload_mass: kg.
        weights: Terminal cost weights.
        settings: Rate, gains and downsampling; default `SimulationSettings()`.
        friction_smoothing: As in `simulate_result`, rad/s.
        initial_state: Plant start [q, v] (rad, rad/s), shape (2 nv,); default the trajectory's
            first node (the references always start there).
    """
    settings = settings or SimulationSettings()
    plant = _plant(robot, actuators, payload_mass, weights, settings, friction_smoothing)
    start = _start(trajectory) if initial_state is None else np.asarray(initial_state, float)
    if start.shape != (2 * robot.nv,):
        raise TaskError(
            f"initial_state has shape {start.shape}, expected ({2 * robot.nv},)",
            hint="pass [q, v] for every joint",
        )
    return _run_job(_Job(plant, trajectory, np.asarray(task.target, dtype=float), start))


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


def _plant(
    robot: RobotModel,
    actuators: Sequence[ActuatorParameters],
    payload_mass: float,
    weights: CostWeights,
    settings: SimulationSettings,
    friction_smoothing: float,
) -> _Plant:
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
    return _Plant(robot, model, drive, weights, settings, float(friction_smoothing))


def _start(trajectory: TaskTrajectory) -> FloatArray:
    """The trajectory's first node as a plant state [q, v]."""
    return np.concatenate([trajectory.q[0], trajectory.v[0]])


def _run_job(job: _Job) -> TaskSimulation:
    """Simulate one work unit (module level, so worker processes can run it)."""
    steps = max(1, round(job.trajectory.duration * job.plant.settings.rate))
    dt = job.trajectory.duration / steps
    reference = _reference(job, steps)
    q, v, demand, applied = _integrate(job, reference, dt)
    return _measure(job, reference, dt, q, v, demand, applied)


def _reference(job: _Job, steps: int) -> _Reference:
    """Zero-order-hold references sampled at every simulation step."""
    trajectory = job.trajectory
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
    data = job.plant.model.createData()
    inertia = np.array(
        [np.diag(pin.crba(job.plant.model, data, q_nodes[j])) for j in range(intervals)]
    )  # crba includes model.armature
    gain = job.plant.settings.velocity_gain * inertia / job.plant.drive.gear_ratio
    return _Reference(q=q_ref, v=v_ref, tau_ff=trajectory.tau_m[k[:-1]], gain=gain[k[:-1]])


def _integrate(
    job: _Job, reference: _Reference, dt: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Run the closed loop; returns q, v (S + 1, nv), demanded and applied tau_m (S, nv)."""
    model, drive, nv = job.plant.model, job.plant.drive, job.plant.model.nv
    data, aba, smoothing = model.createData(), pin.aba, job.plant.friction_smoothing
    steps = reference.tau_ff.shape[0]
    q_hist, v_hist = np.empty((steps + 1, nv)), np.empty((steps + 1, nv))
    demand, applied = np.empty((steps, nv)), np.empty((steps, nv))
    q, v = job.initial_state[:nv].copy(), job.initial_state[nv:].copy()
    q_hist[0], v_hist[0] = q, v
    kp = job.plant.settings.position_gain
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


def _measure(
    job: _Job,
    reference: _Reference,
    dt: float,
    q: FloatArray,
    v: FloatArray,
    demand: FloatArray,
    applied: FloatArray,
) -> TaskSimulation:
    """Metrics of a full-rate run and its downsampled traces."""
    trajectory, ratio = job.trajectory, job.plant.drive.gear_ratio
    power = np.asarray(electrical_power(job.plant.drive, v[:-1] * ratio, applied), dtype=float)
    energy = float(dt * np.sum(np.maximum(power, 0.0)))
    position_error = float(np.linalg.norm(job.target - job.plant.robot.payload_position(q[-1])))
    terminal = (
        job.plant.weights.w_t * trajectory.duration + job.plant.weights.w_pos * position_error**2
    )
    error = reference.q - q
    saturated = np.count_nonzero(np.any(applied != demand, axis=1))
    every = np.arange(0, applied.shape[0], job.plant.settings.record_every)
    return TaskSimulation(
        name=trajectory.name,
        duration=float(trajectory.duration),
        energy=energy,
        predicted_energy=float(trajectory.energy),
        cost=float(energy + terminal),
        predicted_cost=float(trajectory.cost),
        position_error=position_error,
        predicted_position_error=float(trajectory.position_error),
        max_tracking_error=float(np.max(np.abs(error))),
        rms_tracking_error=float(np.sqrt(np.mean(error**2))),
        saturation_time=float(dt * saturated),
        timepts=every * dt,
        q=q[every],
        q_ref=reference.q[every],
        v=v[every],
        tau_m=applied[every],
        motor_speed=v[every] * ratio,
    )


def _relative_error(value: float, reference: float) -> float:
    """|value - reference| / |reference| (inf when the reference is 0 and value is not)."""
    gap = abs(value - reference)
    if reference == 0.0:
        return 0.0 if gap == 0.0 else float("inf")
    return gap / abs(reference)


__all__ = [
    "SimulationReport",
    "SimulationSettings",
    "TaskSimulation",
    "plant_model",
    "simulate_result",
    "simulate_trajectory",
]
