"""Multistart co-design: the landscape in gamma is flat and non-convex (METHOD.md), so equal
problems started elsewhere can end a few percent apart. Extra starts are drawn reproducibly
inside the design bounds (masses uniform, ratios log-uniform), solved as independent work units,
and the best usable one is kept; the spread is reported so a user sees how much it mattered.
"""

from __future__ import annotations

import numpy as np

from codesign.model.design import Design, DesignBounds
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult
from codesign.parallel import unit_cancel
from codesign.solvers.solve import solve_problem

START_SEED = 20261213
"""Seed of the extra starting designs (fixed: reruns start from the same designs)."""


def start_designs(initial: Design, bounds: DesignBounds, count: int) -> list[Design]:
    """The session's initial design, then `count - 1` seeded random designs inside the bounds."""
    rng = np.random.default_rng(START_SEED)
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
