"""Multistart co-design: the landscape in gamma is flat and non-convex (METHOD.md), so equal
problems started elsewhere can end a few percent apart.

The starts are the session's initial design and seeded random designs inside the design bounds
(masses uniform, ratios log-uniform). By default each start is first *screened*: co-designed on
a coarse grid (`MultistartSettings.screen_points`, about a quarter of the cost of a full solve
at the paper's N_p = 35), as independent work units on the run's pool; the best screened design
is then *refined* by one full co-design started from it. Without screening (screen_points 0, or
at least the session's N_p) every start is a full co-design and the cheapest is kept. Either way
the spread of the starts (best, worst, their ratio, every design) is reported.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from codesign.errors import TaskError
from codesign.model.design import Design, DesignBounds
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult
from codesign.parallel import WorkerPool, run_units, unit_cancel
from codesign.solvers.solve import IterationCallback, solve_problem

START_SEED = 20261213
"""Default seed of the extra starting designs (fixed: reruns start from the same designs)."""


@dataclass(frozen=True, slots=True)
class MultistartSettings:
    """How many co-design starts, and how they are screened."""

    starts: int = 4
    """Starts in all: the initial design, then `starts - 1` seeded random designs."""
    screen_points: int = 12
    """N_p of the screening co-designs; 0 (or >= the problem's N_p): every start in full."""
    seed: int = START_SEED
    """Seed of the random starting designs."""

    def validate(self) -> None:
        """Raise TaskError for a start count below 1 or a screening grid below 3 points."""
        if self.starts < 1:
            raise TaskError(f"MultistartSettings.starts must be >= 1, got {self.starts}")
        if self.screen_points != 0 and self.screen_points < 3:
            raise TaskError(
                f"MultistartSettings.screen_points must be 0 or >= 3, got {self.screen_points}"
            )

    def screens(self, points: int) -> bool:
        """Whether starts are screened on a coarser grid than `points`."""
        return self.starts > 1 and 3 <= self.screen_points < points


@dataclass(frozen=True, slots=True, eq=False)
class MultistartSpread:
    """How far the starts of a multistart co-design ended apart (no trajectories: light)."""

    starts: tuple[Design, ...]
    """Starting designs, the session's initial design first."""
    designs: tuple[Design | None, ...]
    """Where each start ended (None: no design)."""
    costs: tuple[float, ...]
    """Total cost each start ended at (at `screen_points` when screened)."""
    usable: tuple[bool, ...]
    best_start: int
    screen_points: int
    """N_p the starts were solved at; 0: the session's own N_p (every start in full)."""
    refined_cost: float | None
    """Total cost of the full co-design refined from the best screened start (None: none)."""

    @property
    def best_cost(self) -> float:
        """Lowest usable cost (NaN without one)."""
        kept = [c for c, ok in zip(self.costs, self.usable, strict=True) if ok]
        return min(kept) if kept else float("nan")

    @property
    def worst_cost(self) -> float:
        """Highest usable cost (NaN without one)."""
        kept = [c for c, ok in zip(self.costs, self.usable, strict=True) if ok]
        return max(kept) if kept else float("nan")

    @property
    def worst_over_best(self) -> float:
        """worst / best over the usable starts."""
        return self.worst_cost / self.best_cost


@dataclass(frozen=True, slots=True, eq=False)
class MultistartResult:
    """The kept co-design and every start behind it."""

    best: SolveResult
    """The co-design the run keeps (the refined one when screening)."""
    starts: tuple[Design, ...]
    """Starting designs, the session's initial design first."""
    results: tuple[SolveResult, ...]
    """One per start: the screening co-design (coarse grid) or the full one."""
    best_start: int
    """Index of the start the kept co-design came from."""
    screen_points: int
    """N_p of `results` when screened; 0 when every start was a full co-design."""

    @property
    def usable_costs(self) -> list[float]:
        """Total costs of the usable start results, in start order."""
        return [r.total_cost for r in self.results if r.status.usable]

    @property
    def relative_spread(self) -> float:
        """(worst - best) / best over the usable starts (0 with fewer than two)."""
        costs = self.usable_costs
        return (max(costs) - min(costs)) / min(costs) if len(costs) > 1 else 0.0

    def spread(self) -> MultistartSpread:
        """The starts' outcome without their trajectories."""
        return MultistartSpread(
            starts=self.starts,
            designs=tuple(r.design for r in self.results),
            costs=tuple(r.total_cost for r in self.results),
            usable=tuple(r.status.usable for r in self.results),
            best_start=self.best_start,
            screen_points=self.screen_points,
            refined_cost=self.best.total_cost if self.screen_points else None,
        )


def start_designs(
    initial: Design, bounds: DesignBounds, count: int, seed: int = START_SEED
) -> list[Design]:
    """The session's initial design, then `count - 1` seeded random designs inside the bounds."""
    rng = np.random.default_rng(seed)
    nv = initial.motor_mass.size
    starts = [initial]
    low_n, high_n = np.log(bounds.gear_ratio[0]), np.log(bounds.gear_ratio[1])
    for _ in range(count - 1):
        masses = rng.uniform(bounds.motor_mass[0], bounds.motor_mass[1], nv)
        ratios = np.exp(rng.uniform(low_n, high_n, nv))
        starts.append(Design(masses, ratios))
    return starts


def codesign_from(problem: CodesignProblem, gamma: tuple[float, ...]) -> SolveResult:
    """The problem's co-design started from the design gamma (a picklable work unit)."""
    start = Design.from_vector(gamma)
    return solve_problem(problem, initial_design=start, cancel=unit_cancel())


def best_of(results: list[SolveResult]) -> int:
    """Index of the usable result with the lowest total cost (the first if none is usable)."""
    usable = [i for i, result in enumerate(results) if result.status.usable]
    if not usable:
        return 0
    return min(usable, key=lambda i: results[i].total_cost)


def coarse_problem(problem: CodesignProblem, points: int) -> CodesignProblem:
    """The same problem on a grid of `points` collocation points."""
    transcription = dataclasses.replace(problem.setup.transcription, points=points)
    setup = dataclasses.replace(problem.setup, transcription=transcription)
    return dataclasses.replace(problem, setup=setup)


def multistart_codesign(
    problem: CodesignProblem,
    settings: MultistartSettings,
    *,
    pool: WorkerPool | None = None,
    on_iteration: IterationCallback | None = None,
    on_screened: Callable[[int, int], None] | None = None,
    cancel: Callable[[], bool] | None = None,
    on_tasks: Callable[[int, int], None] | None = None,
) -> MultistartResult:
    """Co-design from every start of `settings` (see the module docstring) and keep the best.

    Args:
        problem: The co-design problem; its initial design is the first start.
        settings: Start count, screening grid and seed.
        pool: Where the screening (or extra full) starts run, and where the full co-design
            solved in this process spreads its task solves when it is decomposed.
        on_iteration: Progress of the full co-design solved in this process.
        on_screened: Called with (screened starts done, starts) as each screening ends.
        cancel: Polled by every solve.
        on_tasks: (tasks done, tasks) within each outer iteration of the full co-design solved
            in this process, when it is decomposed.
    """
    settings.validate()
    starts = start_designs(problem.initial_design, problem.bounds, settings.starts, settings.seed)
    points = problem.setup.transcription.points
    if settings.screens(points):
        coarse = coarse_problem(problem, settings.screen_points)
        units = [(coarse, tuple(d.vector)) for d in starts]
        done = [0]

        def screened_one(_index: int, _result: SolveResult) -> None:
            done[0] += 1
            if on_screened is not None:
                on_screened(done[0], len(units))

        screened = run_units(codesign_from, units, cancel=cancel, pool=pool, on_done=screened_one)
        results = [r for r in screened if r is not None]
        index = best_of(results)
        chosen = results[index].design if results and results[index].design is not None else None
        best = solve_problem(
            problem,
            initial_design=chosen or problem.initial_design,
            on_iteration=on_iteration,
            cancel=cancel,
            pool=pool,
            on_tasks=on_tasks,
        )
        return MultistartResult(best, tuple(starts), tuple(results), index, settings.screen_points)
    results = [
        solve_problem(
            problem, on_iteration=on_iteration, cancel=cancel, pool=pool, on_tasks=on_tasks
        )
    ]
    if len(starts) > 1 and not (cancel is not None and cancel()):
        extra = run_units(
            codesign_from,
            [(problem, tuple(d.vector)) for d in starts[1:]],
            cancel=cancel,
            pool=pool,
        )
        results += [r for r in extra if r is not None]
    index = best_of(results)
    return MultistartResult(results[index], tuple(starts), tuple(results), index, 0)
