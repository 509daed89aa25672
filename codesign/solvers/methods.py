"""How a co-design is solved, as values: the one place that knows which solver runs.

- `Monolithic`: all tasks in one NLP sharing gamma: fatrop's stage chain
  (`codesign.solvers.fatrop.builder`, a failure solved again on IPOPT) or IPOPT's sparse NLP
  (`codesign.solvers.ipopt.builder`).
- `Decomposed`: a trust-region step on gamma over per-task solves on the fixed-design fatrop
  chain, with exact sensitivities (`codesign.solvers.decomposed`), spread over a worker pool or
  a Dask cluster.

`codesign_method(problem)` picks the method the problem's `SolverOptions.codesign_method` names;
"auto" is `AUTO_RULE`. Sessions and the app ask the method what it runs (`label`), what to build
before solving (`prepare`) and to solve.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from codesign.errors import TaskError
from codesign.model.design import Design
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult
from codesign.ocp.setup import CancelCheck, IterationCallback
from codesign.parallel import WorkerPool
from codesign.solvers.decomposed.outer import OuterSettings, OuterStep
from codesign.solvers.decomposed.shares import shares_for

METHOD_NAMES = ("auto", "monolithic", "decomposed")
"""The values of `SolverOptions.codesign_method` (session key `solver.codesign_method`)."""

PhaseSink = Callable[[str, bool], None]
"""Called with (what is being built, whether a cancel can interrupt it)."""
TasksProgress = Callable[[int, int], None]
"""Called with (tasks done, tasks in all) within one solve of the tasks (the decomposed
method's outer iteration; the monolithic chain solves them all at once and never calls it)."""


@dataclass(frozen=True, slots=True)
class Monolithic:
    """One NLP over all tasks on `solver` ("fatrop" or "ipopt")."""

    solver: str = "fatrop"
    name: str = "monolithic"

    @property
    def label(self) -> str:
        return "fatrop stage chain" if self.solver == "fatrop" else "IPOPT sparse NLP"

    @property
    def solver_name(self) -> str:
        """The solver the progress starts with; each report names its own
        (`IterationReport.solver`: "ipopt" once a failed fatrop solve is solved again)."""
        return self.solver

    @property
    def starts_interruptibly(self) -> bool:
        """False: the solve looks at the cancel only from its first iteration on."""
        return False

    def prepare(self, problem: CodesignProblem, phase: PhaseSink) -> None:
        """Compile and build the solver of this shape, saying what takes the time."""
        if self.solver != "fatrop":
            return
        from codesign.solvers.fatrop.builder import StageCodesign

        chain = StageCodesign(
            problem.robot, problem.tasks, problem.setup, problem.actuation, problem.bounds
        )
        if chain.needs_compiling():
            phase("compiling the stage functions to C (once per robot and machine)", False)
        if not chain.is_built():
            tasks, points = len(problem.tasks), problem.setup.transcription.points
            phase(
                f"building or loading the fatrop solver for {tasks} tasks x {points} points", False
            )
            chain.compiled_solver()

    def solve(
        self,
        problem: CodesignProblem,
        initial_design: Design,
        *,
        on_iteration: IterationCallback | None = None,
        cancel: CancelCheck | None = None,
        warm_start: SolveResult | None = None,
        pool: WorkerPool | None = None,
        on_tasks: TasksProgress | None = None,
    ) -> SolveResult:
        from codesign.solvers.solve import solve_monolithic

        return solve_monolithic(
            problem, initial_design, on_iteration=on_iteration, cancel=cancel, warm_start=warm_start
        )


@dataclass(frozen=True, slots=True)
class Decomposed:
    """The outer trust-region step on gamma over per-task fatrop solves."""

    settings: OuterSettings = field(default_factory=OuterSettings)
    name: str = "decomposed"

    @property
    def label(self) -> str:
        return "decomposed: trust region on the design over per-task fatrop solves"

    @property
    def solver_name(self) -> str:
        """The progress reports outer iterations (`codesign.solvers.decomposed.outer`)."""
        return "decomposed"

    @property
    def starts_interruptibly(self) -> bool:
        """True: the cancel is looked at between the tasks' solves from the start."""
        return True

    def prepare(self, problem: CodesignProblem, phase: PhaseSink) -> None:
        """Nothing to build ahead: each worker builds its one-task solver on first use."""
        phase("solving the tasks at the initial design (the first outer iteration)", True)

    def solve(
        self,
        problem: CodesignProblem,
        initial_design: Design,
        *,
        on_iteration: IterationCallback | None = None,
        cancel: CancelCheck | None = None,
        warm_start: SolveResult | None = None,
        pool: WorkerPool | None = None,
        on_tasks: TasksProgress | None = None,
    ) -> SolveResult:
        """The co-design from `initial_design` (or the warm start's design), on `pool`'s
        workers or cluster when given, else in this process."""
        from codesign.solvers.solve import prepare_tasks

        tasks = prepare_tasks(problem.robot, problem.tasks, problem.setup)
        problem.bounds.validate(initial_design)
        start = warm_start.design if warm_start and warm_start.design else initial_design
        checked = problem.with_tasks(tasks)
        shares = shares_for(checked, pool)
        try:
            step = OuterStep(checked, shares, self.settings, on_iteration, cancel, on_tasks)
            return step.run(start.vector)
        finally:
            shares.close()


CodesignMethod = Monolithic | Decomposed

AUTO_DECOMPOSED_TASKS = 10
"""`AUTO_RULE`: from this many tasks on, the decomposed method (the measured crossover on arm3
lies between 5 and 20 tasks: docs/decomposed.md, "The auto rule")."""
AUTO_MANY_JOINTS = 6
"""`AUTO_RULE`: robots with this many joints or more get the decomposed method from 2 tasks on:
on arm6 it is faster and lower already at 5 tasks (docs/decomposed.md, "The auto rule")."""
AUTO_RULE = (
    f"decomposed from {AUTO_DECOMPOSED_TASKS} tasks on, and from 2 tasks on for robots of "
    f"{AUTO_MANY_JOINTS} or more joints; monolithic otherwise"
)


def auto_method(tasks: int, joints: int) -> str:
    """The method "auto" picks for `tasks` tasks on a robot of `joints` joints (`AUTO_RULE`)."""
    if tasks >= AUTO_DECOMPOSED_TASKS or (tasks >= 2 and joints >= AUTO_MANY_JOINTS):
        return "decomposed"
    return "monolithic"


def codesign_method(problem: CodesignProblem) -> CodesignMethod:
    """The method `problem.setup.solver.codesign_method` names ("auto": `AUTO_RULE`)."""
    options = problem.setup.solver
    name = options.codesign_method
    if name not in METHOD_NAMES:
        raise TaskError(
            f"unknown co-design method {name!r}",
            hint="choose one of " + ", ".join(METHOD_NAMES),
        )
    if name == "auto":
        name = auto_method(len(problem.tasks), problem.robot.nv)
    if name == "decomposed" and options.codesign_solver == "fatrop":
        return Decomposed()
    return Monolithic(options.codesign_solver)
