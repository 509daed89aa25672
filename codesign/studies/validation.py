"""Held-out validation: how the designs of Table I do on tasks they were not optimised for.

The paper judges each design on the tasks it was co-designed with. Here a second task set,
drawn with another seed, is solved with each design fixed (trajectory optimisation only, as
Table I's case 2): the baseline design, the multi-task co-design and one single-task
co-design (that of the first task, the design a user would get by optimising for one
representative task). A design that generalises keeps its advantage on the unseen tasks.

Every (design, task) pair is an independent work unit on the run's pool.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from codesign.model.design import Design
from codesign.model.tasks import TaskSpec
from codesign.ocp.assembly import combine_task_results
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult, SolveStatus
from codesign.parallel import WorkerPool, run_units, unit_cancel
from codesign.solvers.solve import optimise_trajectories
from codesign.studies.flags import TaskMiss, task_misses

VALIDATED_DESIGNS = ("baseline", "codesign", "single_task")
"""Labels of the designs validated, in Table I order."""

VALIDATION_TITLES = {
    "baseline": "Held-out: baseline design + TO",
    "codesign": "Held-out: multi-task design + TO",
    "single_task": "Held-out: single-task design + TO",
}


@dataclass(frozen=True, slots=True, eq=False)
class HeldOutTasks:
    """Tasks drawn apart from the problem's, to validate its designs on."""

    seed: int
    tasks: tuple[TaskSpec, ...]


VALIDATION_PROGRESS = "validation"
"""The name `on_progress` reports the held-out validation under (in place of a Case)."""


@dataclass(frozen=True, slots=True, eq=False)
class DesignValidation:
    """One design's trajectories optimised on the held-out tasks."""

    label: str
    """One of `VALIDATED_DESIGNS`."""
    design: Design
    result: SolveResult

    @property
    def mean_energy(self) -> float:
        """Mean task energy, J."""
        return self.result.mean_energy

    @property
    def mean_duration(self) -> float:
        """Mean task duration, s."""
        return self.result.mean_duration

    @property
    def mean_cost(self) -> float:
        """Mean task cost."""
        return self.result.mean_cost

    @property
    def misses(self) -> tuple[TaskMiss, ...]:
        """Held-out tasks this design left away from their target."""
        return task_misses(self.result.tasks)


@dataclass(frozen=True, slots=True, eq=False)
class ValidationResult:
    """The held-out task set and every validated design's result on it."""

    seed: int
    """Seed the held-out tasks were drawn with."""
    tasks: tuple[TaskSpec, ...]
    rows: tuple[DesignValidation, ...]

    def row(self, label: str) -> DesignValidation | None:
        """The validation of one design, if it ran."""
        return next((row for row in self.rows if row.label == label), None)


def validation_unit(
    problem: CodesignProblem, design_vector: tuple[float, ...], task: TaskSpec
) -> SolveResult:
    """Trajectory optimisation of one held-out task with a fixed design (a picklable unit)."""
    design = Design.from_vector(design_vector)
    actuators = problem.actuation.for_design(design)
    return optimise_trajectories(
        problem,
        actuators,
        tasks=(task,),
        design=design,
        cancel=unit_cancel(),
    )


def validate_designs(
    problem: CodesignProblem,
    held_out: Sequence[TaskSpec],
    designs: Sequence[tuple[str, Design]],
    *,
    seed: int,
    pool: WorkerPool | None = None,
    workers: int | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    cancel: Callable[[], bool] | None = None,
) -> ValidationResult | None:
    """Optimise the trajectories of every held-out task for each design (None if cancelled).

    Args:
        problem: The co-design problem (robot, actuation model, setup) the designs came from.
        held_out: The unseen tasks.
        designs: (label, design) pairs, label one of `VALIDATED_DESIGNS`.
        seed: The seed `held_out` was drawn with (recorded in the result).
        pool: The run's worker pool; without one, a pool of `workers` is opened.
        on_progress: Called with (units done, units in all) as each one finishes.
        cancel: Polled between units.
    """
    tasks = tuple(held_out)
    units = [(problem, tuple(design.vector), task) for _, design in designs for task in tasks]
    done = [0]

    def progressed(_index: int, _result: SolveResult) -> None:
        done[0] += 1
        if on_progress is not None:
            on_progress(done[0], len(units))

    solved = run_units(
        validation_unit, units, pool=pool, workers=workers, on_done=progressed, cancel=cancel
    )
    if any(r is None or r.status is SolveStatus.CANCELLED for r in solved):
        return None
    parts = [r for r in solved if r is not None]
    rows = []
    for number, (label, design) in enumerate(designs):
        own = parts[number * len(tasks) : (number + 1) * len(tasks)]
        wall = sum(part.wall_time for part in own)
        rows.append(DesignValidation(label, design, combine_task_results(own, tasks, wall)))
    return ValidationResult(seed, tasks, tuple(rows))
