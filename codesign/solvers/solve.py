"""The solve entry points: co-design (one NLP over all tasks, sharing the design) and
trajectory optimisation with the actuators fixed (a parametric design or real catalogue parts).

Each runs on fatrop's stage chain by default (`codesign.solvers.fatrop.builder`,
`codesign.solvers.fatrop.fixed`), a failure solved again with IPOPT on the sparse NLP
(`codesign.solvers.ipopt.builder`, which has both modes). Every result is re-checked
numerically (`codesign.ocp.evaluation`) before it is returned.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence

from codesign.errors import EnvironmentProblem
from codesign.model.actuation import ActuatorParameters
from codesign.model.design import Design
from codesign.model.ratings import DriveRatings
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec, validate_tasks
from codesign.ocp.assembly import (
    SolveRecord,
    combine_task_results,
    initial_trajectory,
    optimised_result,
)
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import IterationReport, SolveResult, SolveStatus
from codesign.ocp.setup import (
    CancelCheck,
    IterationCallback,
    ProblemSetup,
    SolverOptions,
)
from codesign.parallel import WorkerPool
from codesign.solvers.branches import cheapest_solve
from codesign.solvers.fatrop.builder import StageCodesign
from codesign.solvers.fatrop.fixed import StageTrajectories
from codesign.solvers.ipopt.builder import NlpBuilder

__all__ = [
    "CancelCheck",
    "IterationCallback",
    "ProblemSetup",
    "SolverOptions",
    "evaluate_baseline",
    "fixed_design_trajectories",
    "optimise_trajectories",
    "prepare_tasks",
    "solve_monolithic",
    "solve_problem",
]


def solve_monolithic(
    problem: CodesignProblem,
    initial_design: Design,
    *,
    on_iteration: IterationCallback | None = None,
    cancel: CancelCheck | None = None,
    warm_start: SolveResult | None = None,
) -> SolveResult:
    """The monolithic method (`codesign.solvers.methods.Monolithic`): one shared design and
    every task's trajectory in one NLP (paper eq. (6)); callers use `solve_problem`.

    With `codesign_solver = "fatrop"` (the default) a fatrop failure (not a cancel, not the
    iteration limit) is retried once with IPOPT on the sparse NLP, and the result says so in its
    warnings: fatrop lacks IPOPT's restoration heuristics, IPOPT is slower but more forgiving.
    An option the installed fatrop does not know is not retried: it raises EnvironmentProblem.
    """
    robot, setup, bounds, actuation = (
        problem.robot,
        problem.setup,
        problem.bounds,
        problem.actuation,
    )
    bounds.validate(initial_design)
    checked = prepare_tasks(robot, problem.tasks, setup)
    start = warm_start.design if warm_start and warm_start.design else initial_design
    guess_actuators = actuation.for_design(start)
    fatrop = None
    if setup.solver.codesign_solver == "fatrop":
        chain = StageCodesign(robot, checked, setup, actuation, bounds)
        fatrop = chain.solve(guess_actuators, start, warm_start, on_iteration, cancel)
        if fatrop.status is not SolveStatus.FAILED:
            return fatrop
    nlp = NlpBuilder(robot, checked, setup, actuation=actuation, bounds=bounds)
    return _on_ipopt(
        fatrop, lambda: nlp.solve(guess_actuators, start, warm_start, on_iteration, cancel)
    )


def _on_ipopt(fatrop: SolveResult | None, solve: Callable[[], SolveResult]) -> SolveResult:
    """IPOPT's `solve()`, noting in its warnings the fatrop failure it stands in for (if any)."""
    if fatrop is not None:
        _refuse_unsupported_option(fatrop)
    result = solve()
    if fatrop is None:
        return result
    note = f"fatrop stopped with {fatrop.return_code}; solved again with IPOPT"
    return dataclasses.replace(result, warnings=(*result.warnings, note))


UNSUPPORTED_OPTION = "option not supported"
"""What casadi's fatrop interface says of an option its fatrop does not know."""


def _refuse_unsupported_option(fatrop: SolveResult) -> None:
    """An option fatrop does not know is a mismatched install, not a hard problem: retrying on
    IPOPT would hide it behind a slower solve (seen once only in a log), so it is an error."""
    if UNSUPPORTED_OPTION in fatrop.return_code.lower():
        raise EnvironmentProblem(
            f"the installed fatrop refused an option of the co-design: {fatrop.return_code}",
            hint="install the casadi version pyproject.toml pins (pip install -e .)",
        )


def optimise_trajectories(
    problem: CodesignProblem,
    actuators: Sequence[ActuatorParameters],
    *,
    tasks: Sequence[TaskSpec] | None = None,
    design: Design | None = None,
    on_iteration: IterationCallback | None = None,
    cancel: CancelCheck | None = None,
    warm_start: SolveResult | None = None,
    ratings: Sequence[DriveRatings] | None = None,
    on_progress: Callable[[int, int], None] | None = None,
) -> SolveResult:
    """Optimise the trajectory of each of the problem's tasks (or `tasks`) for fixed actuators
    (Table I case 2, selection, held-out validation): `fixed_design_trajectories` on the
    problem's robot and setup; `design` is what the result records as its design."""
    return fixed_design_trajectories(
        problem.robot,
        problem.tasks if tasks is None else tasks,
        actuators,
        setup=problem.setup,
        design=design,
        on_iteration=on_iteration,
        cancel=cancel,
        warm_start=warm_start,
        ratings=ratings,
        on_progress=on_progress,
    )


def fixed_design_trajectories(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    actuators: Sequence[ActuatorParameters],
    *,
    setup: ProblemSetup,
    design: Design | None = None,
    on_iteration: IterationCallback | None = None,
    cancel: CancelCheck | None = None,
    warm_start: SolveResult | None = None,
    ratings: Sequence[DriveRatings] | None = None,
    on_progress: Callable[[int, int], None] | None = None,
) -> SolveResult:
    """`optimise_trajectories` unpacked, for work units that carry the robot, tasks and setup
    but no problem (selection's re-optimisation of catalogue designs).

    With the design fixed the tasks do not interact, so by default each is solved as its own
    small NLP (`SolverOptions.decompose_tasks`): one barrier and line search per task instead
    of one for all, and one compiled solver reused for every task. The NLPs run on
    `SolverOptions.fixed_design_solver` (fatrop's stage chain by default, a failure solved again
    on IPOPT). `on_progress(done, total)` is called as the NLPs finish (one NLP in all when the
    tasks are not decomposed).

    `ratings` (one per joint) adds a catalogue drive's gearhead torque ratings and max input
    speed as constraints (`codesign.model.ratings`); without them only the actuation model's
    own limits apply.
    """
    checked = prepare_tasks(robot, tasks, setup)
    actuators = without_gearhead_law(actuators)
    progress = on_progress or (lambda done, total: None)
    if not setup.solver.decompose_tasks or len(checked) == 1:
        progress(0, 1)
        result = _fixed_design(
            robot, checked, setup, actuators, ratings, design, warm_start, on_iteration, cancel
        )
        progress(1, 1)
        return result
    started = time.perf_counter()
    relay = _RenumberedIterations(on_iteration)
    parts = []
    progress(0, len(checked))
    for index, task in enumerate(checked):
        if cancel is not None and cancel() and parts:
            break
        part_start = _task_slice(warm_start, index, len(checked))
        parts.append(
            _fixed_design(
                robot, (task,), setup, actuators, ratings, design, part_start, relay, cancel
            )
        )
        relay.advance(parts[-1].iterations)
        progress(len(parts), len(checked))
    return combine_task_results(parts, checked, time.perf_counter() - started)


def _fixed_design(
    robot: RobotModel,
    tasks: tuple[TaskSpec, ...],
    setup: ProblemSetup,
    actuators: Sequence[ActuatorParameters],
    ratings: Sequence[DriveRatings] | None,
    design: Design | None,
    warm_start: SolveResult | None,
    on_iteration: IterationCallback | None,
    cancel: CancelCheck | None,
    *,
    branches: bool = True,
) -> SolveResult:
    """One fixed-design NLP on `setup.solver.fixed_design_solver`; a fatrop failure (not a
    cancel, not the iteration limit) is solved again on IPOPT, as in `solve_monolithic`. One
    task without a warm start is solved from each of its IK branches, the cheaper kept
    (`codesign.solvers.branches`; `branches` False: from its own end guess only); one with a
    warm start starts from a small barrier (`ProblemSetup.for_warm_start`)."""
    if warm_start is not None:
        setup = setup.for_warm_start()
    if branches and warm_start is None and len(tasks) == 1:
        return cheapest_solve(
            robot,
            tasks[0],
            lambda start, report, stop: _fixed_design(
                robot, (start,), setup, actuators, ratings, design, None, report, stop,
                branches=False,
            ),
            on_iteration,
            cancel,
        )  # fmt: skip
    fatrop = None
    if setup.solver.fixed_design_solver == "fatrop":
        chain = StageTrajectories(robot, tasks, setup, actuators, ratings)
        fatrop = chain.solve(list(actuators), design, warm_start, on_iteration, cancel)
        if fatrop.status is not SolveStatus.FAILED:
            return fatrop
    nlp = NlpBuilder(robot, tasks, setup, fixed_actuators=actuators, ratings=ratings)
    return _on_ipopt(
        fatrop, lambda: nlp.solve(list(actuators), design, warm_start, on_iteration, cancel)
    )


def without_gearhead_law(
    actuators: Sequence[ActuatorParameters],
) -> list[ActuatorParameters]:
    """The actuators without the fitted gearhead strength (`catalogues.gearhead_torque`).

    The law steers the continuous co-design towards ratios real gearheads carry; a trajectory
    optimisation with the design fixed (Table I case 2, held-out validation) keeps the
    actuation model's own limits, as before the law, and real parts their `DriveRatings`.
    Kept there, the inactive row made IPOPT cycle to max_iter on one of the default run's tasks
    (docs/decisions.md, "Fixed-design trajectory optimisations leave the gearhead law out").
    """
    return [dataclasses.replace(act, gearhead_peak_torque=math.inf) for act in actuators]


class _RenumberedIterations:
    """Forwards per-task iteration reports numbered continuously across tasks."""

    def __init__(self, target: IterationCallback | None) -> None:
        self.target, self.offset = target, 0

    def __call__(self, report: IterationReport) -> None:
        if self.target is not None:
            self.target(dataclasses.replace(report, iteration=report.iteration + self.offset))

    def advance(self, iterations: int) -> None:
        self.offset += iterations + 1


def _task_slice(warm_start: SolveResult | None, index: int, count: int) -> SolveResult | None:
    """The warm start of one task, as a one-task result."""
    if warm_start is None or len(warm_start.tasks) != count:
        return None
    return dataclasses.replace(warm_start, tasks=(warm_start.tasks[index],))


def evaluate_baseline(
    problem: CodesignProblem,
    *,
    design: Design | None = None,
    actuators: Sequence[ActuatorParameters] | None = None,
    tasks: Sequence[TaskSpec] | None = None,
) -> SolveResult:
    """Evaluate the trapezoidal initial trajectories of the problem's tasks (or `tasks`)
    without optimising (Table I case 1): with the problem's actuation at `design` (default its
    initial design), or with `actuators` as given (the result's design is then `design`)."""
    robot, setup = problem.robot, problem.setup
    if actuators is None:
        design = problem.initial_design if design is None else design
        actuators = problem.actuation.for_design(design)
    checked = prepare_tasks(robot, problem.tasks if tasks is None else tasks, setup)
    started = time.perf_counter()
    duration = setup.transcription.initial_duration
    solution = [(*initial_trajectory(robot, task, actuators, setup), duration) for task in checked]
    record = SolveRecord(
        status=SolveStatus.EVALUATED,
        return_code="evaluated",
        iterations=0,
        wall_time=time.perf_counter() - started,
        solver_time=0.0,
        evaluation_time=0.0,
        objective=float("nan"),
    )
    return optimised_result(
        robot, checked, setup, solution, actuators=actuators, design=design, record=record
    )


def prepare_tasks(
    robot: RobotModel, tasks: Sequence[TaskSpec], setup: ProblemSetup
) -> tuple[TaskSpec, ...]:
    """The tasks checked against the robot, with the setup's weights, transcription and
    payload validated: what every solve checks before it starts (TaskError if not)."""
    setup.validate()
    return validate_tasks(robot, tasks)


def solve_problem(
    problem: CodesignProblem,
    *,
    tasks: Sequence[TaskSpec] | None = None,
    initial_design: Design | None = None,
    on_iteration: IterationCallback | None = None,
    cancel: CancelCheck | None = None,
    warm_start: SolveResult | None = None,
    pool: WorkerPool | None = None,
    on_tasks: Callable[[int, int], None] | None = None,
) -> SolveResult:
    """The problem's co-design: all its tasks from its initial design unless given, by the
    method its setup names (`codesign.solvers.methods`); `pool` is where a decomposed
    co-design spreads its task solves (None: this process), `on_tasks(done, total)` hears
    its tasks finish within each outer iteration."""
    from codesign.solvers.methods import codesign_method

    if tasks is not None:
        problem = problem.with_tasks(tuple(tasks))
    method = codesign_method(problem)
    return method.solve(
        problem,
        problem.initial_design if initial_design is None else initial_design,
        on_iteration=on_iteration,
        cancel=cancel,
        warm_start=warm_start,
        pool=pool,
        on_tasks=on_tasks,
    )
