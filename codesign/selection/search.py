"""Re-optimise catalogue designs best estimate first, and stop once no other can win.

Every design has an estimate (`codesign.selection.estimate`): the co-design's motion costed
with its parts. Re-optimisation lowers a cost below its estimate by a share e, so a design whose
estimate satisfies ``estimate (1 - e) >= best`` cannot beat the best exact cost found. Designs
are solved in waves in estimate order until the next one's estimate passes that bound, or until
`SelectionSettings.max_designs` designs have been solved (the bound on work; the result says
which rule stopped the search). Each design starts from the cheapest solved design one joint's
parts away, where there is one (`neighbour`), else from the co-design's motion.

e is `SHARE_SAFETY` times the largest share seen on the designs solved so far, and at least
`SelectionSettings.estimate_error` (2 %). Measured on two full enumerations (docs/decisions.md,
"Selection's stopping rule"): the winner had the best estimate in both, the share grows with a
design's estimate (arm6_paper, 1,024 designs: 1.5-2.5 % over the best 150, up to 8.9 % far
out, where the exact costs stay above the winner's); with e = 1.5 x the largest share seen the
search solved 52 of the 1,024 (134 with a fixed 5 %) and 10 of arm3's 192 (36), each time
the full enumeration's winner.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from dataclasses import dataclass

from codesign.ocp.results import SolveResult
from codesign.parallel import WorkerPool, default_workers
from codesign.selection.reoptimise import Job, Ratings, SolveContext, reoptimise_all

SHARE_SAFETY = 1.5
"""The share the bound assumes, against the largest one measured so far (see the module)."""


@dataclass(frozen=True, slots=True)
class SearchPlan:
    """How far the best-first search may go."""

    estimate_error: float
    """The least share by which the search assumes a re-optimisation lowers a cost below its
    estimate (1: every design is solved)."""
    max_solved: int
    """Most designs to re-optimise."""
    wave: int
    """Designs re-optimised together (on the pool) between two checks of the bound."""


@dataclass(frozen=True, slots=True, eq=False)
class SearchOutcome:
    """Per design the re-optimisation (None: not solved), and why the search stopped."""

    results: tuple[SolveResult | None, ...]
    cancelled: bool
    stop: str
    """One sentence: the bound was met, every design was solved, or the work limit ended it."""


def solve_best_first(
    context: SolveContext,
    jobs: Sequence[Job],
    ratings: Sequence[Ratings],
    estimates: Sequence[float],
    *,
    plan: SearchPlan,
    exact_cost: Callable[[int, SolveResult], float],
    workers: int | None,
    pool: WorkerPool | None,
    on_progress: Callable[[int, int], None] | None,
    cancel: Callable[[], bool] | None,
) -> SearchOutcome:
    """Re-optimise designs in order of estimate until none left can beat the best.

    Args:
        context: What the solves share.
        jobs: Every design's actuators.
        ratings: Every design's drive ratings (constraints of its solve).
        estimates: Every design's estimated cost.
        plan: The error bound, the work limit and the wave size.
        exact_cost: The ranked cost of a solved design (inf: not usable or over a limit).
        workers: Processes when no pool is given.
        pool: The run's pool.
        on_progress: Called with (designs solved, most designs the search may solve).
        cancel: Polled while solving.
    """
    order = sorted(range(len(jobs)), key=lambda i: (estimates[i], i))
    results: list[SolveResult | None] = [None] * len(jobs)
    best, done, stop, seen = math.inf, 0, "", 0.0
    found: list[tuple[Job, float, SolveResult]] = []
    planned = min(len(jobs), plan.max_solved)
    with ExitStack() as closing:
        if pool is None:
            count = min(workers or default_workers(), max(len(context.tasks), 1))
            pool = closing.enter_context(WorkerPool(count))
        while not stop:
            error = assumed_share(plan, seen)
            stop = _stop_reason(order, done, best, estimates, plan, error)
            if stop:
                break
            wave = order[done : min(done + plan.wave, plan.max_solved)]
            solved, cancelled = reoptimise_all(
                context, [jobs[i] for i in wave], ratings=[ratings[i] for i in wave],
                warm_starts=[neighbour(jobs[i], found) for i in wave],
                workers=workers, pool=pool, cancel=cancel,
                on_progress=_offset(on_progress, done, planned),
            )  # fmt: skip
            for index, result in zip(wave, solved, strict=True):
                results[index] = result
                cost = exact_cost(index, result) if result is not None else math.inf
                if math.isfinite(cost) and result is not None:
                    found.append((jobs[index], cost, result))
                best = min(best, cost)
                if math.isfinite(cost) and estimates[index] > 0.0:
                    seen = max(seen, (estimates[index] - cost) / estimates[index])
            done += len(wave)
            if cancelled:
                return SearchOutcome(tuple(results), True, "cancelled")
    return SearchOutcome(tuple(results), False, stop)


NEIGHBOUR_JOINTS = 1
"""A design starts from a solved one whose parts differ at this many joints at most (its motion
is then closer than the co-design's); from the co-design's motion otherwise."""


def neighbour(job: Job, found: Sequence[tuple[Job, float, SolveResult]]) -> SolveResult | None:
    """The solved design's result to warm-start `job` from: the one sharing the most joints'
    parts with it, the cheaper on a tie, if it differs at `NEIGHBOUR_JOINTS` joints or fewer;
    None (the co-design's motion) otherwise."""
    best: tuple[int, float] | None = None
    chosen = None
    for other, cost, result in found:
        differ = sum(a != b for a, b in zip(job, other, strict=True))
        if differ <= NEIGHBOUR_JOINTS and (best is None or (differ, cost) < best):
            best, chosen = (differ, cost), result
    return chosen


def assumed_share(plan: SearchPlan, seen: float) -> float:
    """The share the bound assumes after the largest share `seen` so far (see the module)."""
    return max(plan.estimate_error, SHARE_SAFETY * seen)


def _stop_reason(
    order: Sequence[int],
    done: int,
    best: float,
    estimates: Sequence[float],
    plan: SearchPlan,
    error: float | None = None,
) -> str:
    """Why the search ends before solving design ``order[done]`` ("" to go on); `error` is the
    share an exact cost may lie below its estimate (None: the plan's)."""
    error = plan.estimate_error if error is None else error
    if done >= len(order):
        return f"every design re-optimised ({len(order)})"
    bound = estimates[order[done]] * (1.0 - error)
    if bound >= best:
        return (
            f"{done} of {len(order)} designs re-optimised: the next estimate "
            f"{estimates[order[done]]:.4g} less {error:.1%} cannot beat the best "
            f"cost {best:.4g}"
        )
    if done >= plan.max_solved:
        return (
            f"work limit: {done} of {len(order)} designs re-optimised "
            f"(SelectionSettings.max_designs); the next estimate {estimates[order[done]]:.4g} "
            f"might still beat {best:.4g}"
        )
    return ""


def _offset(
    report: Callable[[int, int], None] | None, before: int, planned: int
) -> Callable[[int, int], None] | None:
    """Progress of one wave as progress of the whole search."""
    if report is None:
        return None
    return lambda done, _total: report(before + done, planned)
