"""How a solve ended, read off IPOPT's and fatrop's statistics; and the shared iteration monitor."""

from __future__ import annotations

import math

import pytest

from codesign.ocp.results import IterationReport, SolveStatus
from codesign.solvers.monitor import IterationMonitor
from codesign.solvers.status import fatrop_outcome, ipopt_outcome


def _report(k: int, objective: float = 1.0) -> IterationReport:
    nan = math.nan
    return IterationReport(k, objective, nan, nan, nan, nan, 0.0)


@pytest.mark.parametrize(
    ("return_status", "status"),
    [
        ("Solve_Succeeded", SolveStatus.CONVERGED),
        ("Solved_To_Acceptable_Level", SolveStatus.ACCEPTABLE),
        ("Maximum_Iterations_Exceeded", SolveStatus.MAX_ITER),
        ("Restoration_Failed", SolveStatus.RESTORATION_FAILED),
        ("User_Requested_Stop", SolveStatus.CANCELLED),
        ("Invalid_Number_Detected", SolveStatus.FAILED),
    ],
)
def test_ipopt_return_strings(return_status: str, status: SolveStatus) -> None:
    stats = {
        "return_status": return_status,
        "iter_count": 7,
        "t_wall_total": 9.0,
        "t_wall_nlp_f": 0.5,
        "t_wall_nlp_hess_l": 1.5,
        "iterations": {"obj": [3.0, 2.5]},
    }
    outcome = ipopt_outcome(stats, 5.0)
    assert (outcome.status, outcome.return_code, outcome.iterations) == (status, return_status, 7)
    assert (outcome.evaluation_time, outcome.solver_time, outcome.objective) == (2.0, 3.0, 2.5)


@pytest.mark.parametrize(
    ("flag", "status", "code"),
    [
        (0, SolveStatus.CONVERGED, "fatrop: Solve_Succeeded"),
        (1, SolveStatus.MAX_ITER, "fatrop: Maximum_Iterations_Exceeded"),
        (2, SolveStatus.ACCEPTABLE, "fatrop: Solved_To_Acceptable_Level"),
        (5, SolveStatus.FAILED, "fatrop: return flag 5"),
    ],
)
def test_fatrop_return_flags(flag: int, status: SolveStatus, code: str) -> None:
    stats = {"iter_count": 12, "fatrop": {"return_flag": flag, "eval_hess_time": 0.25}}
    outcome = fatrop_outcome(stats, 1.0, log=(), stopped=False, objective=4.0)
    assert (outcome.status, outcome.return_code) == (status, code)
    assert outcome.iterations == 11  # fatrop counts the start point as an iteration
    assert (outcome.evaluation_time, outcome.solver_time, outcome.objective) == (0.25, 0.75, 4.0)


def test_a_stopped_or_failed_fatrop_solve() -> None:
    log = (_report(0, 5.0), _report(1, 4.0), _report(2, 3.0))
    stopped = fatrop_outcome({}, 1.0, log=log, stopped=True, objective=math.nan)
    assert (stopped.status, stopped.return_code) == (SolveStatus.CANCELLED, "User_Requested_Stop")
    assert (stopped.iterations, stopped.objective) == (2, 3.0)  # the last report's objective
    failed = fatrop_outcome(
        {"error": "boom", "iter_count": 0}, 0.1, log=(), stopped=False, objective=math.nan
    )
    assert (failed.status, failed.return_code) == (SolveStatus.FAILED, "fatrop: error: boom")
    assert failed.iterations == 0


def test_the_monitor_logs_forwards_and_stops() -> None:
    seen: list[IterationReport] = []
    monitor = IterationMonitor()
    monitor.reset(seen.append, lambda: len(seen) >= 2, 0.0)
    assert monitor.record(_report(0)) is False
    assert monitor.record(_report(1)) is True and monitor.cancelled
    assert [r.iteration for r in monitor.log] == [0, 1] == [r.iteration for r in seen]

    def failing(report: IterationReport) -> None:
        raise ValueError("display gone")

    monitor.reset(failing, None, 0.0)
    assert monitor.record(_report(0)) is True and monitor.stopping
    assert isinstance(monitor.callback_error, ValueError) and not monitor.cancelled
    monitor.reset(seen.append, None, 0.0)
    assert not monitor.stopping and monitor.log == ()


def test_a_muted_monitor_stops_whatever_asks_and_records_nothing() -> None:
    monitor = IterationMonitor()
    monitor.reset(None, None, 0.0)
    monitor.record(_report(0))
    with monitor.muted():
        assert monitor.stopping and monitor.log == ()
    assert not monitor.stopping
