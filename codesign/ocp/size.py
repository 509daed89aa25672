"""How much memory and time a co-design of a given size needs, and the bound checked before a run.

A co-design holds N_t tasks of N_p points each for a robot with nv joints, so what it builds (the
stage chain for fatrop, the sparse NLP and its factorisation for IPOPT) grows with N_t * N_p and
with nv. `estimate_size` turns a size into a peak resident memory and a rough wall time
with a model fitted to measured runs; `check_size` compares that with the memory this machine has
free now and refuses, before anything is built, what would not fit.

Policy (the estimate is a fit, off by tens of per cent, and other programs share the machine):

- refuse when the estimate exceeds `REFUSE_SHARE` (50 %) of the available memory, or N_t * N_p
  exceeds `MAX_TASK_POINTS` on any machine (such a solve would take days);
- warn when it exceeds `WARN_SHARE` (25 %) of the available memory, or the rough time exceeds
  `WARN_WALL_TIME` (one hour);
- otherwise say nothing. "Available" is /proc/meminfo's MemAvailable (free memory plus caches
  the kernel can drop), else free physical pages from `os.sysconf`; unknown skips the memory rule.

Calibration: `python bench/bench_problem_size.py` (each size a fresh process, peak RSS from
`os.wait4`); memory is linear in N_t * N_p and scales by (nv / 3) ** 1.5, wall time is a relative
least-squares quadratic in N_t * N_p at nv = 3, times `joint_time_factor` for other joint counts
(per stage-iteration cost and iterations, calibrated by `bench/bench_estimate_dof.py`). The
measured tables, their dates and machines are in docs/decisions.md ("The problem-size
estimate"); `tests/unit/test_problem_size.py` checks that the constants below reproduce them.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from codesign.errors import TaskError

SOLVERS = ("fatrop", "ipopt")

BASE_MEMORY = 153e6
"""Peak RSS of a co-design process with a tiny problem (interpreter, CasADi, Pinocchio), bytes."""
MEMORY_PER_TASK_POINT = {"fatrop": 162e3, "ipopt": 506e3}
"""Bytes per task point (N_t * N_p) at nv = 3; other joint counts scale by (nv / 3) ** 1.5."""
MEMORY_NV_EXPONENT = 1.5
"""How a task point's memory grows with nv (arm6 against arm3)."""
WALL_TIME_FIT = {"fatrop": (0.758, 2.84e-3, 2.77e-6), "ipopt": (1.0, 5.63e-5, 9.59e-5)}
"""(s, s per task point, s per task point^2) at nv = 3: the iterations grow with N_t * N_p.
Other joint counts multiply the two variable terms by `joint_time_factor`. fatrop's is fitted to
solves with their saved solver loaded, which is what the estimate is shown beside (the phase
"solving", after the solver is built or loaded; docs/decisions.md, "Calibration")."""
RICCATI_SHARE = 0.20
"""Share of a stage-iteration's time at nv = 3 that grows with the cube of the stage's width
(fatrop's Riccati recursion factors and multiplies (n_x + n_u)-square blocks per stage); the
rest is per-stage work that does not grow with it at these sizes (16-wide blocks at nv = 3:
loop and call overhead, memory traffic). Measured: arm6's stage-iteration costs 2.3 times
arm3's, below even an nv^2 law for the stage functions (4), so no separate nv^2 term is
fitted. This and the two exponents below are `codesign.ocp.time_fit`'s fit of its runs."""
ITERATION_NV_EXPONENT = 2.95
"""The iterations at a given N_t * N_p grow as (nv / 3) ** this: arm6 took 7.7 times arm3's
(median over 5 x 12, 5 x 20, 10 x 20: 317/41, 502/49, 578/94), the larger part of its time."""
FIXED_NV_EXPONENT = 3.27
"""The fit's fixed term grows as (nv / 3) ** this: a solve's set-up before its first iteration
(arm6: 7.3 s against the 0.76 s of the arm3 fit)."""
REFERENCE_JOINTS = 3
"""The joint count the coefficients are fitted at (arm3)."""
DECOMPOSED_FIT = (2.2, 0.26)
"""The decomposed co-design at nv = 3, N_p = 35: (s, s per task of a worker's share). Its tasks
are solved in parallel, each worker its share every outer iteration (about 10 of them, flat in
N_t), so the time grows with ceil(N_t / workers); the second term holds the cold first solves
and the warm ones of all outer iterations (fitted on 2 workers; the runs and their command:
docs/decisions.md, "The decomposed estimate")."""
DECOMPOSED_FIXED_NV_EXPONENT = 2.45
"""The decomposed fit's fixed term grows as (nv / 3) ** this (arm6: about 12 s, the one-task
solvers' and derivatives' set-up)."""
DECOMPOSED_TASK_NV_EXPONENT = 1.6
"""A task's solves grow as (nv / 3) ** this times a stage-iteration's cost (arm6: warm solves
take about 3 times arm3's iterations; measured per task 1.9 s against 0.26 s in all)."""

REFUSE_SHARE = 0.5
"""Refuse a run whose estimate exceeds this share of the available memory."""
WARN_SHARE = 0.25
"""Warn about a run whose estimate exceeds this share of the available memory."""
WARN_WALL_TIME = 3600.0
"""Warn about a run whose rough wall time exceeds this, s."""
MAX_TASK_POINTS = 200_000
"""N_t * N_p refused on any machine: about four days of solving by the fit, at nv = 3."""
ENGINE_KNOBS = ("the number of tasks", "Transcription.points")
"""What sets N_t and N_p, as the size advice names them unless told (a session passes its
keys and flags, `sessions.engine_names.SIZE_KNOBS`)."""


@dataclass(frozen=True, slots=True)
class ProblemSize:
    """The dimensions of one co-design."""

    tasks: int
    """N_t."""
    points: int
    """N_p, collocation points per task."""
    joints: int
    """nv, actuated joints."""
    solver: str = "fatrop"
    """"fatrop" or "ipopt"."""
    copies: int = 1
    """Co-designs held in memory at once (parallel workers of a study or multistart)."""
    method: str = "monolithic"
    """"monolithic" (one NLP over all tasks) or "decomposed" (its tasks on `workers`)."""
    workers: int = 1
    """Processes a decomposed co-design spreads its tasks over."""

    @property
    def task_points(self) -> int:
        """N_t * N_p."""
        return self.tasks * self.points

    def scaled_task_points(self, exponent: float) -> float:
        """N_t * N_p * (nv / 3) ** exponent: the arm3 task points costing as much."""
        return self.task_points * _joint_scale(self, exponent)


@dataclass(frozen=True, slots=True)
class SizeEstimate:
    """What a co-design of `size` is expected to take."""

    size: ProblemSize
    memory: float
    """Peak resident memory of all `size.copies` processes together, bytes."""
    wall_time: float
    """Rough wall time of one co-design on one core, s."""


@dataclass(frozen=True, slots=True)
class SizeCheck:
    """An accepted size, with a warning when it is large for this machine."""

    estimate: SizeEstimate
    available: float | None
    """Available memory when checked, bytes (None: unknown)."""
    warning: str = ""
    """One line, empty when the size is comfortable."""


def estimate_size(size: ProblemSize) -> SizeEstimate:
    """The fitted peak memory and rough wall time of a co-design of `size`.

    Raises:
        TaskError: The solver is not one of `SOLVERS`.
    """
    if size.solver not in SOLVERS:
        raise TaskError(
            f"SolverOptions.codesign_solver: unknown solver {size.solver!r}",
            hint=f"use one of {', '.join(SOLVERS)}",
        )
    one = BASE_MEMORY + MEMORY_PER_TASK_POINT[size.solver] * size.scaled_task_points(
        MEMORY_NV_EXPONENT
    )
    if size.method == "decomposed":
        return SizeEstimate(size, one * max(size.copies, 1), decomposed_time(size))
    fixed = WALL_TIME_FIT[size.solver][0] * _joint_scale(size, FIXED_NV_EXPONENT)
    wall = fixed + variable_time(size)
    return SizeEstimate(size, one * max(size.copies, 1), wall)


def decomposed_time(size: ProblemSize) -> float:
    """The rough wall time of a decomposed co-design of `size` (`DECOMPOSED_FIT`), s."""
    fixed, per_task = DECOMPOSED_FIT
    share = math.ceil(size.tasks / max(size.workers, 1))
    task = per_task * _stage_iteration_factor(size.joints) * (size.points / 35.0)
    return (
        fixed * _joint_scale(size, DECOMPOSED_FIXED_NV_EXPONENT)
        + task * _joint_scale(size, DECOMPOSED_TASK_NV_EXPONENT) * share
    )


def variable_time(size: ProblemSize) -> float:
    """The wall time of `size` beyond the fit's fixed term, s: the arm3 fit's terms in N_t * N_p,
    times `joint_time_factor`."""
    _, linear, quadratic = WALL_TIME_FIT[size.solver]
    x = size.task_points
    return joint_time_factor(size.joints) * (linear * x + quadratic * x**2)


def stage_width(joints: int) -> int:
    """n_x + n_u of an interval of the co-design's stage chain: the state q, v (2 nv), the
    duration (1) and the carried design (2 nv: motor mass and gear ratio), and the control nv
    (`codesign.solvers.fatrop.stage_functions`)."""
    return 5 * joints + 1


def joint_time_factor(joints: int) -> float:
    """How many times longer the variable part of a co-design on `joints` joints takes than on
    arm3's 3 at the same N_t and N_p: the cost of a stage-iteration (`RICCATI_SHARE` of it
    cubic in `stage_width`) times the iterations (`ITERATION_NV_EXPONENT`)."""
    return _stage_iteration_factor(joints) * (joints / REFERENCE_JOINTS) ** ITERATION_NV_EXPONENT


def _stage_iteration_factor(joints: int) -> float:
    """A stage-iteration's cost on `joints` joints against arm3's (`RICCATI_SHARE`)."""
    cube = (stage_width(joints) / stage_width(REFERENCE_JOINTS)) ** 3
    return 1.0 - RICCATI_SHARE + RICCATI_SHARE * cube


def available_memory() -> float | None:
    """Memory a new process can use now, bytes: MemAvailable, else free pages; None if unknown."""
    try:
        for line in Path("/proc/meminfo").read_text(encoding="ascii").splitlines():
            if line.startswith("MemAvailable:"):
                return float(line.split()[1]) * 1024.0  # the file says kB and means KiB
    except (OSError, ValueError, IndexError):
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, OSError, ValueError):
        return None


def check_size(
    size: ProblemSize,
    *,
    available: float | None = None,
    knobs: tuple[str, str] = ENGINE_KNOBS,
) -> SizeCheck:
    """Accept `size` (with a warning when it is large for this machine) or refuse it.

    Args:
        size: The co-design's dimensions.
        available: Free memory in bytes; None reads it from this machine (`available_memory`).
        knobs: What sets N_t and N_p, named in the advice (option/session key).

    Raises:
        TaskError: N_t * N_p exceeds `MAX_TASK_POINTS`, or the memory estimate exceeds
            `REFUSE_SHARE` of the available memory; the message gives the estimate, what the
            machine has and the largest N_p (or N_t) that would be accepted.
    """
    _check_positive(size)
    estimate = estimate_size(size)
    free = available_memory() if available is None else available
    share = estimate.memory / free if free else 0.0
    needs = (
        f"{describe_size(size)} needs about {_bytes(estimate.memory)} of memory and roughly "
        f"{format_duration(estimate.wall_time)}"
    )
    if size.task_points > MAX_TASK_POINTS:
        raise TaskError(
            f"problem too large: {needs}; N_t x N_p above {MAX_TASK_POINTS:,} is refused on "
            f"any machine ({_bytes(free)} available here)",
            hint=_advice(size, free, knobs),
        )
    if share > REFUSE_SHARE:
        raise TaskError(
            f"problem too large: {needs}; this machine has {_bytes(free)} available and "
            f"refuses runs above {REFUSE_SHARE:.0%} of it",
            hint=_advice(size, free, knobs),
        )
    warning = ""
    if share > WARN_SHARE or estimate.wall_time > WARN_WALL_TIME:
        advice = _advice(size, free, knobs, fitting=WARN_SHARE, wall_time=WARN_WALL_TIME)
        warning = (
            f"large problem: {needs} ({share:.0%} of the {_bytes(free)} available); {advice} "
            f"to stay within {WARN_SHARE:.0%} of it and {format_duration(WARN_WALL_TIME)}"
        )
    return SizeCheck(estimate, free, warning)


def largest_task_points(
    size: ProblemSize,
    available: float | None,
    share: float,
    *,
    wall_time: float | None = None,
) -> int:
    """The largest N_t * N_p of `size`'s robot and solver within `share` of `available` (and
    within `wall_time` seconds when given), at most `MAX_TASK_POINTS`."""
    largest = MAX_TASK_POINTS
    if available is not None:
        per_task_point = MEMORY_PER_TASK_POINT[size.solver] * _joint_scale(size, MEMORY_NV_EXPONENT)
        budget = share * available / max(size.copies, 1) - BASE_MEMORY
        largest = min(largest, int(budget / per_task_point))
    if wall_time is not None:
        fixed, linear, quadratic = WALL_TIME_FIT[size.solver]
        fixed *= _joint_scale(size, FIXED_NV_EXPONENT)
        budget = max(wall_time - fixed, 0.0) / joint_time_factor(size.joints)
        # the positive root of quadratic x^2 + linear x = budget
        x = (-linear + (linear**2 + 4 * quadratic * budget) ** 0.5) / (2 * quadratic)
        largest = min(largest, int(x))
    return max(0, largest)


def _joint_scale(size: ProblemSize, exponent: float) -> float:
    return (size.joints / REFERENCE_JOINTS) ** exponent


def _advice(
    size: ProblemSize,
    available: float | None,
    knobs: tuple[str, str],
    *,
    fitting: float = REFUSE_SHARE,
    wall_time: float | None = None,
) -> str:
    """What to lower, and to what, naming the larger of N_p and N_t first."""
    room = largest_task_points(size, available, fitting, wall_time=wall_time)
    points, tasks = room // size.tasks, room // size.points
    tasks_knob, points_knob = knobs
    by_points = f"{points_knob} to at most {points:,}" if points >= 3 else ""
    by_tasks = f"{tasks_knob} to at most {tasks:,}" if tasks >= 1 else ""
    options = [by_points, by_tasks] if size.points >= size.tasks else [by_tasks, by_points]
    options = [option for option in options if option]
    if not options:
        return f"lower both {points_knob} and {tasks_knob}"
    return "lower " + " or ".join(options)


def _check_positive(size: ProblemSize) -> None:
    for name, value in (("N_t", size.tasks), ("N_p", size.points), ("nv", size.joints)):
        if value < 1:
            raise TaskError(f"problem size: {name} must be at least 1, got {value}")


def describe_size(size: ProblemSize) -> str:
    """`N_t=50 x N_p=35 on 3 joints (fatrop)`, for a message."""
    text = f"N_t={size.tasks:,} x N_p={size.points:,} on {size.joints} joints ({size.solver}"
    return f"{text})" if size.copies <= 1 else f"{text}, {size.copies} at once)"


def _bytes(count: float | None) -> str:
    if count is None:
        return "an unknown amount of memory"
    return f"{count / 1e9:,.1f} GB" if count >= 1e9 else f"{count / 1e6:.0f} MB"


def format_duration(seconds: float) -> str:
    """A rough duration in the largest unit that keeps it above 2 (`40 s`, `3 min`, `5 h`)."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 2 * 3600:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.0f} h"
    if seconds < 2 * 365 * 86400:
        return f"{seconds / 86400:,.0f} days"
    return f"{seconds / (365 * 86400):,.0f} years"
