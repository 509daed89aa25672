"""Bounds on the work a run repeats beside its co-design, checked before anything is built.

`codesign.ocp.size` bounds one co-design (N_t x N_p against the machine's memory). A run also
repeats solves: held-out validation tasks (one fixed-design solve per task and validated design),
multistart co-designs, a study's points, the selection's candidate designs on every task. Each
count is refused above a stated cap, and any of them when its rough time exceeds
`MAX_REPEATED_WALL_TIME`; the message names the key that sets the count and the time estimate.

The time of a repeated co-design (multistart, a study point) is the co-design fit's; that of a
fixed-design solve (validation, selection) only the fit's marginal part (its linear and quadratic
terms, without the fixed cost of a co-design's set-up); times the count, shared between the
workers. Rough, as the fit is.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from codesign.errors import TaskError
from codesign.ocp.size import (
    ProblemSize,
    describe_size,
    estimate_size,
    format_duration,
    variable_time,
)

MAX_VALIDATION_TASKS = 1_000
"""Held-out validation tasks accepted (each solved for every validated design)."""
MAX_MULTISTART = 100
"""Multistart co-designs accepted."""
MAX_STUDY_POINTS = 1_000
"""Points of one study accepted."""
MAX_SELECTION_SOLVES = 100_000
"""selection.max_designs x N_t fixed-design solves accepted (the default 256 x 50 is 12,800)."""
MAX_REPEATED_WALL_TIME = 4 * 86400.0
"""Rough time of a repeated workload refused on any machine, s (as `MAX_TASK_POINTS`: days)."""


@dataclass(frozen=True, slots=True)
class Workload:
    """A count of solves a run repeats, and the size of one."""

    key: str
    """The option or session key that sets `count`, named in the refusal."""
    count: int
    """How many the key asks for (tasks, starts, points, designs x tasks)."""
    cap: int
    """The largest `count` accepted."""
    unit: ProblemSize
    """One solve's size."""
    solves_per_count: int = 1
    """Solves per unit of `count` (a held-out task is solved for each validated design)."""
    codesigns: bool = False
    """Each solve is a whole co-design (multistart, study points), which costs the fit's fixed
    term too; otherwise a fixed-design trajectory solve, which costs only its marginal part."""


def repeated_solve_time(unit: ProblemSize, *, codesign: bool = False) -> float:
    """Rough wall time of one solve of `unit` on one core, s: the co-design fit, or its
    marginal part (no fixed term) for a fixed-design solve."""
    if codesign:
        return estimate_size(dataclasses.replace(unit, copies=1)).wall_time
    return variable_time(unit)


def check_workload(workload: Workload, *, workers: int = 1) -> float:
    """Accept `workload` and return its rough wall time in s, or refuse it.

    Args:
        workload: The repeated solves.
        workers: Processes sharing them.

    Raises:
        TaskError: The count exceeds its cap, or the rough time `MAX_REPEATED_WALL_TIME`; the
            message names the key, the count, the size of one solve and the time estimate.
    """
    count, key = workload.count, workload.key
    one = repeated_solve_time(workload.unit, codesign=workload.codesigns)
    share = max(workers, 1)
    seconds = count * workload.solves_per_count * one / share
    needs = (
        f"{key} = {count:,}: {count * workload.solves_per_count:,} solves of "
        f"{describe_size(workload.unit)} take roughly {format_duration(seconds)}"
    )
    if count > workload.cap:
        raise TaskError(
            f"too much work: {needs}; above {workload.cap:,} is refused on any machine",
            hint=f"lower {key} to at most {workload.cap:,}",
        )
    if seconds > MAX_REPEATED_WALL_TIME:
        fitting = int(MAX_REPEATED_WALL_TIME * share / (one * workload.solves_per_count))
        raise TaskError(
            f"too much work: {needs}; above {format_duration(MAX_REPEATED_WALL_TIME)} is "
            "refused on any machine",
            hint=f"lower {key} to at most {fitting:,}, or the tasks or points of each solve",
        )
    return seconds
