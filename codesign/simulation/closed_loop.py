"""Closed-loop forward simulation of optimised trajectories at a high rate (paper Sec. IV-C).

Each task's trajectory is tracked by the joint controllers on the simulated plant
(`codesign.simulation.plant`: the plant equation, the references and the control law), and what
the simulation measures (energy, cost, tracking error, saturation) is set against what the
optimiser predicted. Tasks are independent: they are split into one work unit per worker, and
each unit steps its tasks together (`codesign.simulation.plant.integrate_tasks`). What a run
measures is `codesign.simulation.reports`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from codesign.errors import TaskError
from codesign.model.actuation import ActuatorParameters, electrical_power
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult, TaskTrajectory
from codesign.ocp.setup import CostWeights
from codesign.parallel import WorkerPool, default_workers, run_units, unit_cancel
from codesign.simulation.held_energy import held_torque_energy
from codesign.simulation.plant import (
    Plant,
    Reference,
    build_plant,
    integrate_tasks,
    plant_model,
    step_references,
)
from codesign.simulation.reports import SimulationReport, TaskSimulation, simulation_report
from codesign.simulation.settings import SimulationSettings

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True, eq=False)
class _Job:
    """One task's work unit."""

    plant: Plant
    trajectory: TaskTrajectory
    target: FloatArray
    initial_state: FloatArray
    """Plant start [q, v], shape (2 nv,)."""


Member = tuple[int, int, _Job]
"""(which result, which task, its work) of one task in a multi-result run."""


def simulate_result(
    problem: CodesignProblem,
    result: SolveResult,
    *,
    tasks: Sequence[TaskSpec] | None = None,
    settings: SimulationSettings | None = None,
    workers: int | None = None,
    pool: WorkerPool | None = None,
) -> SimulationReport:
    """Simulate every task of `result` in closed loop and compare with the optimiser.

    Args:
        problem: What the result was solved for: its robot, and the payload, terminal cost
            weights and friction smoothing of its setup.
        result: Its trajectories and numeric actuators.
        tasks: The tasks in the order of `result.tasks` (their targets are used); default the
            problem's.
        settings: Rate, gains and downsampling; default `SimulationSettings()`.
        workers: Worker processes; None = one per core, 1 = in this process.
        pool: The run's worker pool (its workers win over `workers`); None opens one.

    Raises:
        TaskError: the tasks do not match the result, or a setting is invalid.
    """
    reports = simulate_results(
        problem, [result], tasks=tasks, settings=settings, workers=workers, pool=pool
    )
    assert reports[0] is not None  # no cancel check, so nothing is dropped
    return reports[0]


def simulate_results(
    problem: CodesignProblem,
    results: Sequence[SolveResult],
    *,
    tasks: Sequence[TaskSpec] | None = None,
    settings: SimulationSettings | None = None,
    workers: int | None = None,
    pool: WorkerPool | None = None,
    cancel: Callable[[], bool] | None = None,
) -> list[SimulationReport | None]:
    """`simulate_result` for several results of the same tasks, in one run on the workers.

    A work unit's cost is mostly per step, not per task (numpy's per-call overhead on small
    arrays, `integrate_tasks`): two workers on one result's 50 tasks took 3.61 s against 3.70 s
    for one (10 kHz, gear-loss model, `bench/bench_simulation.py`). So the results whose
    actuators are the same share one plant and their tasks are stepped together, and the plants
    are spread over the workers before any plant's tasks are split (`_units`). Every task gets
    the same operations as when simulated alone.

    Returns one report per result, in order; None for a result whose units were dropped by
    `cancel` (polled between units). Each report's wall time is that of the whole run.
    """
    robot, setup = problem.robot, problem.setup
    tasks = problem.tasks if tasks is None else tasks
    payload_mass, weights = setup.payload_mass, setup.weights
    friction_smoothing = setup.transcription.friction_smoothing
    started = time.perf_counter()
    settings = settings or SimulationSettings()
    for result in results:
        if len(tasks) != len(result.tasks) or not tasks:
            raise TaskError(
                f"{len(tasks)} tasks given for a result with {len(result.tasks)} trajectories",
                hint="pass the task list the result was solved for",
            )
    plants: dict[tuple[ActuatorParameters, ...], Plant] = {}
    groups: dict[tuple[ActuatorParameters, ...], list[Member]] = {}
    for which, result in enumerate(results):
        key = tuple(result.actuators)
        if key not in plants:
            plants[key] = build_plant(
                robot, result.actuators, payload_mass, weights, settings, friction_smoothing
            )
        for index, (trajectory, task) in enumerate(zip(result.tasks, tasks, strict=True)):
            target = np.asarray(task.target, dtype=float)
            job = _Job(plants[key], trajectory, target, _start(trajectory))
            groups.setdefault(key, []).append((which, index, job))
    workers_at_hand = pool.workers if pool is not None else (workers or default_workers())
    unit_jobs = _units(list(groups.values()), workers_at_hand)
    outcomes = run_units(
        _run_jobs, [(tuple(job for _, _, job in unit),) for unit in unit_jobs],
        workers=workers, pool=pool, cancel=cancel,
    )  # fmt: skip
    by_result: list[list[TaskSimulation | None]] = [[None] * len(tasks) for _ in results]
    dropped = set()
    for unit, simulated in zip(unit_jobs, outcomes, strict=True):
        if simulated is None:
            dropped.update(which for which, _, _ in unit)
            continue
        for (which, index, _), simulation in zip(unit, simulated, strict=True):
            by_result[which][index] = simulation
    wall = time.perf_counter() - started
    return [
        None if which in dropped else simulation_report(by_result[which], settings, wall)
        for which in range(len(results))
    ]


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
        friction_smoothing: Motor speed over which Coulomb friction's sign is smoothed, rad/s;
            use the solve's `Transcription.friction_smoothing`.
        initial_state: Plant start [q, v] (rad, rad/s), shape (2 nv,); default the trajectory's
            first node (the references always start there).
    """
    settings = settings or SimulationSettings()
    plant = build_plant(robot, actuators, payload_mass, weights, settings, friction_smoothing)
    start = _start(trajectory) if initial_state is None else np.asarray(initial_state, float)
    if start.shape != (2 * robot.nv,):
        raise TaskError(
            f"initial_state has shape {start.shape}, expected ({2 * robot.nv},)",
            hint="pass [q, v] for every joint",
        )
    return _run_job(_Job(plant, trajectory, np.asarray(task.target, dtype=float), start))


def _start(trajectory: TaskTrajectory) -> FloatArray:
    """The trajectory's first node as a plant state [q, v]."""
    return np.concatenate([trajectory.q[0], trajectory.v[0]])


def _run_job(job: _Job) -> TaskSimulation:
    """Simulate one task in this process, to the end."""
    simulated = _simulate_jobs((job,), cancel=None)
    assert simulated is not None  # no cancel, so it ran to the end
    return simulated[0]


def _run_jobs(jobs: tuple[_Job, ...]) -> list[TaskSimulation] | None:
    """Simulate a work unit's tasks, stepped together (`integrate_tasks`); module level, so
    worker processes can run it. Every job shares the first one's plant. None when the unit's
    cancel (`unit_cancel`: the pool's stop) fired during it."""
    return _simulate_jobs(jobs, cancel=unit_cancel())


def _simulate_jobs(
    jobs: tuple[_Job, ...], cancel: Callable[[], bool] | None
) -> list[TaskSimulation] | None:
    plant = jobs[0].plant
    steps = [max(1, round(job.trajectory.duration * plant.settings.rate)) for job in jobs]
    dts = [job.trajectory.duration / count for job, count in zip(jobs, steps, strict=True)]
    references = [
        step_references(plant, job.trajectory, count)
        for job, count in zip(jobs, steps, strict=True)
    ]
    runs = integrate_tasks(plant, references, [job.initial_state for job in jobs], dts, cancel)
    if runs is None:
        return None
    return [
        _measure(job, reference, dt, *run)
        for job, reference, dt, run in zip(jobs, references, dts, runs, strict=True)
    ]


def _units(groups: list[list[Member]], workers: int) -> list[list[Member]]:
    """Work units of one plant each, longest first (the pool hands them out in order).

    A unit costs about 0.44 ms per step whatever its tasks, and 6 us per task and step more
    (arm3, gear-loss model: 25 tasks at 10 kHz 2.96 s, 50 tasks 3.70 s, in one process), so
    a plant is split between workers only when there are workers to spare: for the simulate
    stage's three results on two plants, 2 units took 6.4 s and 6 units 9.0 s, against 11.7 s
    for the results one after the other (50 tasks each, 2 workers).
    """
    per_plant = max(1, workers // len(groups))
    units = []
    for members in groups:
        durations = [job.trajectory.duration for _, _, job in members]
        units.extend([members[i] for i in chunk] for chunk in _chunks(durations, per_plant))
    return sorted(units, key=lambda unit: -sum(job.trajectory.duration for _, _, job in unit))


def _chunks(durations: Sequence[float], units: int) -> list[list[int]]:
    """Indices into `durations` split into at most `units` chunks of about equal simulated time
    (longest first, dealt out back and forth)."""
    units = max(1, min(units, len(durations)))
    chunks: list[list[int]] = [[] for _ in range(units)]
    longest_first = sorted(range(len(durations)), key=lambda i: -durations[i])
    for rank, index in enumerate(longest_first):
        lap, seat = divmod(rank, units)
        chunks[seat if lap % 2 == 0 else units - 1 - seat].append(index)
    return chunks


def _measure(
    job: _Job,
    reference: Reference,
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
    feedback = float(np.sqrt(np.mean((applied - reference.tau_ff) ** 2)))
    feed_forward = float(np.sqrt(np.mean(reference.tau_ff**2)))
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
        feedback_share=feedback / feed_forward if feed_forward > 0.0 else 0.0,
        timepts=every * dt,
        q=q[every],
        q_ref=reference.q[every],
        v=v[every],
        tau_m=applied[every],
        motor_speed=v[every] * ratio,
        held_energy=held_torque_energy(job.plant.drive, trajectory),
    )


__all__ = [
    "SimulationSettings",
    "plant_model",
    "simulate_result",
    "simulate_results",
    "simulate_trajectory",
]
