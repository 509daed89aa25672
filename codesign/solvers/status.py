"""What a solver's statistics say about its solve: status, return code, iterations, timings.

The one place where IPOPT's return strings and fatrop's return flags become a `SolveStatus`.
Return codes keep IPOPT's names for both solvers (fatrop's prefixed "fatrop: "), so a reader of
a result or a log sees one vocabulary.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from codesign.ocp.results import IterationReport, SolveStatus

IPOPT_STATUS = {
    "Solve_Succeeded": SolveStatus.CONVERGED,
    "Solved_To_Acceptable_Level": SolveStatus.ACCEPTABLE,
    "Maximum_Iterations_Exceeded": SolveStatus.MAX_ITER,
    "Maximum_CpuTime_Exceeded": SolveStatus.MAX_ITER,
    "Maximum_WallTime_Exceeded": SolveStatus.MAX_ITER,
    "Infeasible_Problem_Detected": SolveStatus.INFEASIBLE,
    "Restoration_Failed": SolveStatus.RESTORATION_FAILED,
    "User_Requested_Stop": SolveStatus.CANCELLED,
}
"""IPOPT's return strings; any other is a failure."""
FATROP_FLAGS = {0: SolveStatus.CONVERGED, 1: SolveStatus.MAX_ITER, 2: SolveStatus.ACCEPTABLE}
"""fatrop's return flags (read off its runs: 2 is its acceptable-level stop)."""
FATROP_CODES = {
    0: "Solve_Succeeded",
    1: "Maximum_Iterations_Exceeded",
    2: "Solved_To_Acceptable_Level",
}
"""fatrop's flags by IPOPT's names for the same outcome."""
CANCELLED_CODE = "User_Requested_Stop"


@dataclass(frozen=True, slots=True)
class SolverOutcome:
    """How the solver call itself ended (the solve template adds wall time and log)."""

    status: SolveStatus
    return_code: str
    iterations: int
    solver_time: float
    """Time inside the solver excluding function evaluations, s."""
    evaluation_time: float
    """Time in NLP function/derivative evaluations, s."""
    objective: float
    """Unscaled objective at the returned point."""


def ipopt_outcome(stats: Mapping, seconds: float) -> SolverOutcome:
    """IPOPT's `solver.stats()` after a call that took `seconds` of wall time."""
    return_code = str(stats.get("return_status", "unknown"))
    evaluation = sum(
        float(value)
        for key, value in stats.items()
        if key.startswith("t_wall_") and key != "t_wall_total"
    )
    return SolverOutcome(
        status=IPOPT_STATUS.get(return_code, SolveStatus.FAILED),
        return_code=return_code,
        iterations=int(stats.get("iter_count", 0)),
        solver_time=max(seconds - evaluation, 0.0),
        evaluation_time=evaluation,
        objective=float(stats.get("iterations", {}).get("obj", [float("nan")])[-1]),
    )


def fatrop_outcome(
    stats: Mapping,
    seconds: float,
    *,
    log: tuple[IterationReport, ...],
    stopped: bool,
    objective: float,
) -> SolverOutcome:
    """fatrop's statistics (with "error" when the call raised) after `seconds` of wall time.

    `stopped`: the monitor stopped the solve (cancel, failing report callback); `objective` is
    the unscaled objective of the returned point, replaced by the last report's when stopped.
    """
    status, return_code = fatrop_status(stats, stopped)
    # fatrop counts the starting point as an iteration; IPOPT counts steps taken.
    steps = max(len(log) if stopped else int(stats["iter_count"]), 1) - 1
    # fatrop times its own evaluations; the rest of the wall time is its linear algebra.
    evaluation = sum(
        float(value)
        for key, value in stats.get("fatrop", {}).items()
        if key.startswith("eval_") and key.endswith("_time")
    )
    return SolverOutcome(
        status=status,
        return_code=return_code,
        iterations=steps,
        solver_time=max(seconds - evaluation, 0.0),
        evaluation_time=evaluation,
        objective=log[-1].objective if stopped and log else objective,
    )


def fatrop_status(stats: Mapping, stopped: bool) -> tuple[SolveStatus, str]:
    """(status, return code) from fatrop's statistics; codes named as IPOPT names them."""
    if stopped:
        return SolveStatus.CANCELLED, CANCELLED_CODE
    if "error" in stats:
        return SolveStatus.FAILED, f"fatrop: error: {stats['error']}"
    flag = int(stats.get("fatrop", {}).get("return_flag", -1))
    code = f"fatrop: {FATROP_CODES.get(flag, f'return flag {flag}')}"
    return FATROP_FLAGS.get(flag, SolveStatus.FAILED), code
