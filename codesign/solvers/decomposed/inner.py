"""The inner problems of the decomposed co-design: each task's trajectory optimisation at a
given design gamma, solved on the fixed-design fatrop chain, with V_i and its derivatives.

A `TaskShare` is a fixed set of the problem's tasks; it solves them at a trial gamma, each
warm-started from its last accepted solution, and returns per task the result and the
`TaskValue` (V_i, gradient, Hessian). It is what a worker holds (the pool's units carry one,
a Dask actor keeps one): only gamma goes in, and the small per-task values come back.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from codesign.model.design import Design
from codesign.model.tasks import TaskSpec
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import IterationReport, SolveResult, SolveStatus
from codesign.solvers.branches import branch_starts, cheapest
from codesign.solvers.decomposed.sensitivity import TaskSensitivity, TaskValue
from codesign.solvers.fatrop.fixed import StageTrajectories
from codesign.solvers.ipopt.builder import NlpBuilder

Vector = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True, eq=False)
class TaskOutcome:
    """One task solved at one gamma."""

    index: int
    """The task's position in the problem."""
    status: SolveStatus
    iterations: int
    """Inner solver iterations."""
    violation: float
    """The solution's recomputed worst constraint violation."""
    value: TaskValue | None
    """V_i and its derivatives; None when the inner solve is not usable."""
    result: SolveResult | None = None
    """The one-task trajectory optimisation (no iteration log); None in the light
    outcomes a Dask actor returns per outer iteration (it keeps the results itself)."""

    @property
    def usable(self) -> bool:
        return self.value is not None

    def light(self) -> TaskOutcome:
        """The outcome without its trajectories."""
        return dataclasses.replace(self, result=None)


class TaskShare:
    """A fixed set of one problem's tasks and their warm starts, solved at trial designs.

    Also a Dask actor's class (`codesign.solvers.decomposed.shares.ActorShares`): its public
    methods are what the actor serves.
    """

    def __init__(self, problem: CodesignProblem, indices: Sequence[int]) -> None:
        self.problem = problem
        self.indices = tuple(int(i) for i in indices)
        self.warm: dict[int, SolveResult] = {}
        self.last: list[TaskOutcome] = []
        self._sensitivities: dict[int, TaskSensitivity] = {}
        self._warm_setup = problem.setup.for_warm_start()

    def evaluate(
        self,
        gamma: Sequence[float],
        *,
        cancel: Callable[[], bool] | None = None,
        on_task: Callable[[], None] | None = None,
    ) -> list[TaskOutcome]:
        """Every task of the share at `gamma`, each from its warm start (fewer if cancelled);
        `on_task` is called as each one finishes.

        The outcomes are kept as `last` until `commit` makes them the warm starts (a trial
        the outer step rejects leaves the warm starts as they were).
        """
        design = Design.from_vector(np.asarray(gamma, dtype=float))
        outcomes = []
        for index in self.indices:
            if cancel is not None and cancel():
                break
            outcomes.append(self._solve(index, design, cancel))
            if on_task is not None:
                on_task()
        self.last = outcomes
        return outcomes

    def evaluate_light(self, gamma: Sequence[float]) -> list[TaskOutcome]:
        """`evaluate` returning the outcomes without their trajectories."""
        return [outcome.light() for outcome in self.evaluate(gamma)]

    def commit(self) -> None:
        """Keep the last evaluation's usable solutions as the tasks' warm starts."""
        for outcome in self.last:
            if outcome.usable and outcome.result is not None:
                self.warm[outcome.index] = outcome.result

    def accepted_results(self) -> list[tuple[int, SolveResult]]:
        """(task index, result) of every committed solution."""
        return [(i, self.warm[i]) for i in self.indices if i in self.warm]

    def _solve(self, index: int, design: Design, cancel: Callable[[], bool] | None) -> TaskOutcome:
        task = self.problem.tasks[index]
        spent = 0
        if index in self.warm:
            outcome = self._solve_task(index, task, design, cancel)
            if outcome.usable or (cancel is not None and cancel()):
                return outcome
            # A warm solve past its budget (or failed) would reject the whole trial and shrink
            # the step (UR3 at N_p 20: half of 37 outer iterations rejected so, the trust
            # region down to 1e-8): solve the task cold instead, as at its first solve.
            spent = outcome.iterations
        # The branches are ranked by the solver's objective (V_i to 1e-9 of itself): only the
        # kept one needs V_i's derivatives, 5 ms a solve.
        kept, outcomes = cheapest(
            branch_starts(self.problem.robot, task),
            lambda start, limit: self._solve_task(
                index, start, design, cancel, limit, cold=True, valued=False
            ),
            _objective,
            lambda outcome: outcome.iterations,
            cancel,
        )
        kept = self._valued(kept, design)
        return dataclasses.replace(kept, iterations=spent + sum(o.iterations for o in outcomes))

    def _solve_task(
        self,
        index: int,
        task: TaskSpec,
        design: Design,
        cancel: Callable[[], bool] | None,
        limit: int | None = None,
        *,
        cold: bool = False,
        valued: bool = True,
    ) -> TaskOutcome:
        """One solve of the task at `design`, from its warm start if it has one and not `cold`
        (at most `WARM_ITERATION_BUDGET` iterations), else cold (at most `limit`, None: no
        limit); with V_i and its derivatives if `valued` (else see `_valued`)."""
        problem = self.problem
        actuators = problem.actuation.for_design(design)
        warm = None if cold else self.warm.get(index)
        setup = problem.setup if warm is None else self._warm_setup
        chain = StageTrajectories(problem.robot, (task,), setup, actuators)
        budget = _IterationBudget(WARM_ITERATION_BUDGET if warm is not None else limit, cancel)
        result = chain.solve(actuators, design, warm, budget.count, budget.stop)
        if result.status is SolveStatus.FAILED:  # as every fatrop solve here: IPOPT once more
            nlp = NlpBuilder(problem.robot, (task,), setup, fixed_actuators=actuators)
            budget = _IterationBudget(budget.limit, cancel)
            result = nlp.solve(actuators, design, warm, budget.count, budget.stop)
        if budget.spent and result.status is SolveStatus.CANCELLED:
            result = dataclasses.replace(result, status=SolveStatus.MAX_ITER)
        result = dataclasses.replace(result, iteration_log=())
        outcome = TaskOutcome(
            index=index,
            status=result.status,
            iterations=result.iterations,
            violation=result.max_constraint_violation,
            value=None,
            result=result,
        )
        return self._valued(outcome, design) if valued else outcome

    def _valued(self, outcome: TaskOutcome, design: Design) -> TaskOutcome:
        """`outcome` with V_i and its derivatives at `design` when its solve is usable."""
        result = outcome.result
        if result is None or not _solved(result) or outcome.value is not None:
            return outcome
        sensitivity = self._sensitivity(outcome.index, design)
        sensitivity.rescale(design)
        value = sensitivity.evaluate(sensitivity.point(result.tasks, design.vector))
        return dataclasses.replace(outcome, value=value)

    def _sensitivity(self, index: int, design: Design) -> TaskSensitivity:
        # Its rows' scales are retaken at each design it evaluates (`rescale`), so what it
        # returns does not depend on the design it was built at: a pool worker first meets a
        # share at whichever iteration the queue hands it over, and when the scales stayed
        # those of the first use, runs on the pool differed (8 to 12 outer iterations).
        if index not in self._sensitivities:
            problem = self.problem
            self._sensitivities[index] = TaskSensitivity(
                problem.robot,
                (problem.tasks[index],),
                problem.setup,
                problem.actuation,
                problem.bounds,
                design,
            )
        return self._sensitivities[index]


def _solved(result: SolveResult) -> bool:
    """A solve whose point is an inner optimum (not merely evaluated)."""
    return result.status.usable and result.status is not SolveStatus.EVALUATED


def _objective(outcome: TaskOutcome) -> float:
    result = outcome.result
    return result.objective if result is not None and _solved(result) else np.inf


WARM_ITERATION_BUDGET = 250
"""Inner iterations a warm-started solve may take; one that needs more leaves its trial
unusable, so the outer step shrinks (warm solves take 10-50 iterations; on arm6 at 50 tasks
one went on towards the 3,000-iteration limit, tens of seconds, stalling the whole iteration)."""


class _IterationBudget:
    """Stops a solve after `limit` iterations, through the solver's cancel check."""

    def __init__(self, limit: int | None, cancel: Callable[[], bool] | None) -> None:
        self.limit, self.cancel = limit, cancel
        self.iterations, self.spent = 0, False

    def count(self, _report: IterationReport) -> None:
        self.iterations += 1

    def stop(self) -> bool:
        if self.cancel is not None and self.cancel():
            return True
        self.spent = self.limit is not None and self.iterations >= self.limit
        return self.spent


def split_tasks(count: int, shares: int) -> list[list[int]]:
    """Task indices dealt round-robin into `shares` non-empty shares (tasks differ in cost by
    where they go, not by their index, so dealing balances better than blocks)."""
    shares = max(1, min(shares, count))
    return [list(range(start, count, shares)) for start in range(shares)]
