"""Component selection: from a continuous co-design to ranked sets of real catalogue parts.

Paper Sec. III-C. For each joint, the catalogue motors at the k masses just below and the k just
above the optimal motor mass are taken (among motors of equal mass, the first by power rating with
a feasible gearhead), and for each of them the k compatible gearheads just below and above the
optimal ratio: k = 1 gives the paper's up to 4 combinations per joint. Pairs that the co-design
trajectories already overload are dropped (`codesign.selection.feasibility`), the surviving
per-joint options are combined into designs, and every task is re-optimised for each design with
its real parameters (design fixed), warm-started from the co-design. Designs are ranked by total
cost. The re-optimisations run in spawned worker processes (`SelectionSettings.workers`); each
worker receives the robot, tasks, setup and warm start once, then one design's actuators per job.

Compatibility is maxon's combination data (`Catalogue.gearheads_for`) plus
`SelectionSettings.extra_pairings`. maxon lists no gearhead for the EC 90 flat, so without a
pairing an EC 90 flat has no candidates: it is rejected with a reason saying so. The default
pairing is the paper's (EC 90 flat with GP 52 C, `catalogues.friction.PAPER_PAIRINGS`).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import multiprocessing
import os
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from catalogues.friction import PAPER_PAIRINGS, FrictionModel
from catalogues.records import Catalogue, MotorRecord
from codesign.errors import EnvironmentProblem, SelectionError
from codesign.model.actuation import ActuatorParameters
from codesign.model.design import Design
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.results import SolveResult, SolveStatus
from codesign.parallel import ignore_interrupts
from codesign.selection.feasibility import (
    ActiveConstraint,
    JointParts,
    Rejection,
    active_constraints,
    joint_options,
    pair_rejections,
    trajectory_loads,
)
from codesign.solvers.solve import ProblemSetup, optimise_trajectories

POST_SOLVE_TOLERANCE = 1e-3
"""Relative allowance when the re-optimised trajectories are checked against catalogue limits."""

__all__ = [
    "ActiveConstraint",
    "Candidate",
    "JointParts",
    "Rejection",
    "SelectionResult",
    "SelectionSettings",
    "select_components",
]


@dataclass(frozen=True, slots=True)
class SelectionSettings:
    """How many catalogue neighbours to try, from which families, and how to solve them."""

    neighbours: int = 1
    """k: motors just below and just above the optimal mass, and gearheads around the ratio."""
    motor_families: tuple[str, ...] | None = None
    """Motor families to choose from; ``None``: every bare, selectable motor in the catalogue."""
    voltages: tuple[float, ...] | None = None
    """Nominal motor voltages in V to keep; ``None`` keeps all."""
    extra_pairings: Mapping[str, tuple[str, ...]] = field(
        default_factory=lambda: dict(PAPER_PAIRINGS)
    )
    """Motor family -> gearhead families paired beyond maxon's lists. Without an entry, a family
    maxon lists no gearhead for (EC 90 flat) has no candidates."""
    workers: int | None = None
    """Parallel solver processes; ``None``: ``os.cpu_count()``; 1 solves in this process."""
    max_designs: int = 256
    """Refuse to re-optimise more designs than this (SelectionError)."""
    limit_tolerance: float = 0.0
    """Relative allowance over each catalogue limit before a pair is rejected (0.2: 20 %)."""

    def validate(self) -> None:
        """Raise SelectionError for settings selection cannot use."""
        if self.neighbours < 1:
            raise SelectionError(
                f"SelectionSettings.neighbours must be >= 1, got {self.neighbours}",
                hint="use 1 or 2 (parts on each side of the optimum)",
            )
        if self.workers is not None and self.workers < 1:
            raise SelectionError(
                f"SelectionSettings.workers must be >= 1, got {self.workers}",
                hint="leave it unset to use every core",
            )
        if self.max_designs < 1:
            raise SelectionError(
                f"SelectionSettings.max_designs must be >= 1, got {self.max_designs}"
            )
        if not (math.isfinite(self.limit_tolerance) and self.limit_tolerance >= 0.0):
            raise SelectionError(
                f"SelectionSettings.limit_tolerance must be >= 0, got {self.limit_tolerance}",
                hint="0 rejects a pair as soon as a load exceeds a catalogue limit",
            )


@dataclass(frozen=True, slots=True, eq=False)
class Candidate:
    """One catalogue design, re-optimised over every task."""

    rank: int | None
    """1 = best total cost among usable solves; ``None`` for a solve that did not converge."""
    parts: tuple[JointParts, ...]
    """One entry per joint."""
    actuators: tuple[ActuatorParameters, ...]
    """Numeric actuator parameters of the parts, per joint."""
    result: SolveResult | None = None
    """The trajectory optimisation with these parts (``None`` only when built for export)."""
    active_constraints: tuple[ActiveConstraint, ...] = ()
    """Actuator limits the re-optimised trajectories ride on."""
    limit_violations: tuple[str, ...] = ()
    """Catalogue limits the NLP does not enforce (gearhead torque and input speed, motor max
    speed) that the re-optimised trajectories exceed."""

    @property
    def status(self) -> SolveStatus | None:
        """How the re-optimisation ended (``None`` without a result)."""
        return None if self.result is None else self.result.status

    @property
    def total_cost(self) -> float:
        """Weighted sum of task costs (NaN without a result)."""
        return math.nan if self.result is None else self.result.total_cost

    @property
    def mean_energy(self) -> float:
        """Mean task energy, J (NaN without a result)."""
        return math.nan if self.result is None else self.result.mean_energy

    @property
    def mean_duration(self) -> float:
        """Mean task duration, s (NaN without a result)."""
        return math.nan if self.result is None else self.result.mean_duration

    @property
    def total_mass(self) -> float:
        """Mass of every motor and gearhead, kg."""
        return sum(part.mass for part in self.parts)

    @property
    def part_numbers(self) -> tuple[tuple[str, str], ...]:
        """(motor, gearhead) part numbers per joint."""
        return tuple((p.motor.part_number, p.gearhead.part_number) for p in self.parts)


@dataclass(frozen=True, slots=True, eq=False)
class SelectionResult:
    """Ranked catalogue designs, the ones whose solve failed, and why other parts were dropped."""

    candidates: tuple[Candidate, ...]
    """Usable solves, best total cost first."""
    failed: tuple[Candidate, ...]
    """Solves that did not converge (see `Candidate.status`)."""
    rejections: tuple[Rejection, ...]
    """Parts dropped before any solve, with reasons."""
    options_per_joint: tuple[tuple[JointParts, ...], ...]
    """Pairs that passed the checks, per joint; the designs are their product."""
    wall_time: float
    """Whole selection, s."""
    cancelled: bool = False
    """The user stopped the selection; the lists hold what finished."""

    @property
    def winner(self) -> Candidate | None:
        """The best candidate, if any solve was usable."""
        return self.candidates[0] if self.candidates else None


def select_components(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    codesign_result: SolveResult,
    catalogue: Catalogue,
    friction: FrictionModel,
    *,
    setup: ProblemSetup,
    settings: SelectionSettings | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    cancel: Callable[[], bool] | None = None,
) -> SelectionResult:
    """Choose catalogue motors and gearheads near a co-design and rank them by re-optimisation.

    Args:
        robot: The robot the co-design was made for.
        tasks: The co-design's tasks, in the same order as `codesign_result.tasks`.
        codesign_result: A usable co-design (it must carry a `Design`); also the warm start.
        catalogue: Where the parts come from.
        friction: Friction model; supplies measured friction of a pair when it has one.
        setup: The setup of the co-design (same points, weights and payload).
        settings: Neighbour count, families, pairings and workers.
        on_progress: Called with (solves done, solves in total).
        cancel: Polled while solving; True stops the remaining solves.

    Raises:
        SelectionError: no design in the result, a result that is not usable, no motor in the
            chosen families, or more designs than `SelectionSettings.max_designs`.
    """
    started = time.perf_counter()
    settings = settings or SelectionSettings()
    settings.validate()
    design = _checked_design(codesign_result, tasks, robot)
    loads = trajectory_loads(codesign_result.tasks, list(design.gear_ratio), robot.joint_names)
    motors = _motors(catalogue, settings)
    options, rejections = [], []
    for j, joint_loads in enumerate(loads):
        target = (float(design.motor_mass[j]), float(design.gear_ratio[j]))
        found, dropped = joint_options(
            joint_loads, target, motors, catalogue, friction,
            count=settings.neighbours, pairings=settings.extra_pairings,
            tolerance=settings.limit_tolerance,
        )  # fmt: skip
        options.append(found)
        rejections += dropped
    designs = _designs(options, robot.joint_names, settings)
    context = _SolveContext(robot, tuple(tasks), setup, codesign_result)
    jobs = [tuple(actuator for _, actuator in design) for design in designs]
    results, cancelled = _run_solves(context, jobs, settings.workers, on_progress, cancel)
    ranked, failed = _rank(designs, results, robot.joint_names)
    return SelectionResult(
        candidates=ranked,
        failed=failed,
        rejections=tuple(rejections),
        options_per_joint=tuple(tuple(parts for parts, _ in found) for found in options),
        wall_time=time.perf_counter() - started,
        cancelled=cancelled,
    )


def _checked_design(result: SolveResult, tasks: Sequence[TaskSpec], robot: RobotModel) -> Design:
    if result.design is None:
        raise SelectionError(
            "the result has no continuous design to select parts for",
            hint="select components from a co-design result",
        )
    if not result.status.usable:
        raise SelectionError(
            f"the co-design ended with status '{result.status.value}'",
            hint="select components only from a converged co-design",
        )
    if len(result.tasks) != len(tasks) or result.design.motor_mass.size != robot.nv:
        raise SelectionError(
            f"the co-design has {len(result.tasks)} tasks and {result.design.motor_mass.size} "
            f"joints, but {len(tasks)} tasks and {robot.nv} joints were given",
            hint="pass the robot and tasks the co-design was solved for",
        )
    return result.design


def _motors(catalogue: Catalogue, settings: SelectionSettings) -> tuple[MotorRecord, ...]:
    motors = catalogue.filter_motors(
        settings.motor_families, settings.voltages, bare_only=True, selectable_only=True
    )
    if not motors:
        raise SelectionError(
            f"no selectable bare motor in families {settings.motor_families or 'all'} "
            f"at voltages {settings.voltages or 'all'}",
            hint="widen catalogue.motor_families or catalogue.voltages in the session",
        )
    return motors


def _designs(
    options: Sequence[Sequence[tuple[JointParts, ActuatorParameters]]],
    joint_names: Sequence[str],
    settings: SelectionSettings,
) -> list[tuple[tuple[JointParts, ActuatorParameters], ...]]:
    """Every combination of one option per joint, refusing more than `max_designs`."""
    count = math.prod(len(found) for found in options)
    if count > settings.max_designs:
        per_joint = ", ".join(f"{n}: {len(o)}" for n, o in zip(joint_names, options, strict=True))
        raise SelectionError(
            f"{count} catalogue designs ({per_joint} options per joint) exceed the limit of "
            f"{settings.max_designs} re-optimisations",
            hint=f"lower catalogue.neighbours (now {2 * settings.neighbours}: "
            f"{settings.neighbours} on each side of the optimum), restrict "
            "catalogue.motor_families or catalogue.voltages, or (from Python) raise "
            "SelectionSettings.max_designs",
        )
    return list(itertools.product(*options))


def _rank(
    designs: Sequence[tuple[tuple[JointParts, ActuatorParameters], ...]],
    results: Sequence[SolveResult | None],
    joint_names: Sequence[str],
) -> tuple[tuple[Candidate, ...], tuple[Candidate, ...]]:
    """Usable solves by total cost (ties: design order), then the failed ones in design order."""
    usable, failed = [], []
    for index, (design, result) in enumerate(zip(designs, results, strict=True)):
        if result is None:
            continue  # cancelled before it started
        parts = tuple(parts for parts, _ in design)
        actuators = tuple(actuator for _, actuator in design)
        candidate = Candidate(
            rank=None,
            parts=parts,
            actuators=actuators,
            result=result,
            active_constraints=active_constraints(result.tasks, actuators, joint_names),
            limit_violations=_limit_violations(result, parts, joint_names),
        )
        (usable if result.status.usable else failed).append((index, candidate))
    usable.sort(key=lambda pair: (pair[1].total_cost, pair[0]))
    ranked = tuple(dataclasses.replace(c, rank=rank) for rank, (_, c) in enumerate(usable, 1))
    return ranked, tuple(candidate for _, candidate in failed)


def _limit_violations(
    result: SolveResult, parts: Sequence[JointParts], joint_names: Sequence[str]
) -> tuple[str, ...]:
    """Catalogue limits the re-optimised trajectories exceed (the NLP only has motor limits)."""
    ratios = [p.gearhead.ratio for p in parts]
    loads = trajectory_loads(result.tasks, ratios, joint_names)
    return tuple(
        rejection.reason
        for joint_loads, p in zip(loads, parts, strict=True)
        for rejection in pair_rejections(
            joint_loads, p.motor, p.gearhead, tolerance=POST_SOLVE_TOLERANCE
        )
    )


# -- re-optimisation, in this process or in a pool of worker processes ---------------------------

POLL_INTERVAL = 0.2
"""How often the pool loop checks `cancel`, s."""
Job = tuple[ActuatorParameters, ...]


@dataclass(frozen=True, slots=True, eq=False)
class _SolveContext:
    """What every re-optimisation shares; pickled once per worker process."""

    robot: RobotModel
    tasks: tuple[TaskSpec, ...]
    setup: ProblemSetup
    warm_start: SolveResult


_WORKER: dict[str, Any] = {}
"""The context and stop event of this worker process (set by `_init_worker`)."""


def _init_worker(context: _SolveContext, stop: Any) -> None:
    ignore_interrupts()  # a terminal's Ctrl-C reaches the whole group: the parent cancels
    _WORKER["context"], _WORKER["stop"] = context, stop


def _solve_in_worker(job: Job) -> SolveResult:
    return _solve(_WORKER["context"], job, _WORKER["stop"].is_set)


def _solve(context: _SolveContext, job: Job, cancel: Callable[[], bool] | None) -> SolveResult:
    """Re-optimise every task with the design's actuators, warm-started from the co-design."""
    warm_start = _rescaled_warm_start(context.warm_start, [float(a.gear_ratio) for a in job])
    return optimise_trajectories(
        context.robot, context.tasks, job, setup=context.setup, cancel=cancel,
        warm_start=warm_start,
    )  # fmt: skip


def _rescaled_warm_start(result: SolveResult, ratios: Sequence[float]) -> SolveResult:
    """The co-design's motion with motor torque and speed moved to the new gear ratios.

    The joint torque ``n tau_m`` and joint speed are kept, so the guess still satisfies the
    co-design's dynamics up to the change in reflected inertia and friction.
    """
    scale = np.array([float(a.gear_ratio) for a in result.actuators]) / np.asarray(ratios)
    tasks = tuple(
        dataclasses.replace(t, tau_m=t.tau_m * scale, motor_speed=t.motor_speed / scale)
        for t in result.tasks
    )
    return dataclasses.replace(result, tasks=tasks, iteration_log=(), primal=None)


def _run_solves(
    context: _SolveContext,
    jobs: Sequence[Job],
    workers: int | None,
    on_progress: Callable[[int, int], None] | None,
    cancel: Callable[[], bool] | None,
) -> tuple[list[SolveResult | None], bool]:
    """One result per job (``None``: cancelled before it started), and whether it was cancelled."""
    report = on_progress or (lambda done, total: None)
    report(0, len(jobs))
    count = min(workers or os.cpu_count() or 1, len(jobs))
    if count <= 1:
        return _run_here(context, jobs, report, cancel)
    return _run_pool(context, jobs, count, report, cancel)


def _run_here(
    context: _SolveContext,
    jobs: Sequence[Job],
    report: Callable[[int, int], None],
    cancel: Callable[[], bool] | None,
) -> tuple[list[SolveResult | None], bool]:
    results: list[SolveResult | None] = [None] * len(jobs)
    for index, job in enumerate(jobs):
        if cancel is not None and cancel():
            return results, True
        results[index] = _solve(context, job, cancel)
        report(index + 1, len(jobs))
    cancelled = any(r is not None and r.status is SolveStatus.CANCELLED for r in results)
    return results, cancelled


def _run_pool(
    context: _SolveContext,
    jobs: Sequence[Job],
    workers: int,
    report: Callable[[int, int], None],
    cancel: Callable[[], bool] | None,
) -> tuple[list[SolveResult | None], bool]:
    """Solve in `workers` spawned processes (spawn: safe from a threaded UI, on every OS)."""
    spawn = multiprocessing.get_context("spawn")
    stop = spawn.Event()
    results: list[SolveResult | None] = [None] * len(jobs)
    done = 0
    try:
        with ProcessPoolExecutor(
            workers, mp_context=spawn, initializer=_init_worker, initargs=(context, stop)
        ) as pool:
            futures: dict[Future[SolveResult], int] = {
                pool.submit(_solve_in_worker, job): i for i, job in enumerate(jobs)
            }
            pending = set(futures)
            while pending:
                finished, pending = wait(pending, POLL_INTERVAL, return_when=FIRST_COMPLETED)
                for future in (f for f in finished if not f.cancelled()):
                    results[futures[future]] = future.result()
                    done += 1
                    report(done, len(jobs))
                if cancel is not None and not stop.is_set() and cancel():
                    stop.set()
                    for future in pending:
                        future.cancel()
    except BrokenProcessPool as error:
        raise EnvironmentProblem(
            f"a solver process died during component selection ({error})",
            hint="retry with --workers 1",
        ) from None
    return results, stop.is_set()
