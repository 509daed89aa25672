"""The decomposed co-design's revised estimate, from the pace of its own outer iterations."""

from __future__ import annotations

import io
import math

import pytest
from rich.console import Console

from app.cli_progress import ProgressPrinter
from codesign.ocp.pace import (
    AT_LEAST_LEFT,
    EXPECTED_OUTER_ITERATIONS,
    WARM_ITERATIONS_NEEDED,
    WHOLE_OVER_FIRST,
    first_iteration_estimate,
    moved_much,
    pace_estimate,
)
from codesign.ocp.results import IterationReport
from sessions.runs.pipeline import (
    TASKS_AT_TRIAL_DESIGN,
    Stage,
    StageIteration,
    StagePhase,
    StageProgress,
)

UR3_10X35 = (186.66, 189.59, 192.32, 196.86, 202.63, 206.18, 207.74, 209.64, 227.65, 233.46)
"""Elapsed s at each outer iteration of a UR3 co-design (10 x 35, from `codesign-tui new`,
2026-12-25, loaded machine): iteration 0 is 80 % of it."""


def _log(elapsed: tuple[float, ...], solver: str = "decomposed") -> list[IterationReport]:
    return [
        IterationReport(i, 1.0, 0.0, 0.0, float("nan"), 0.3, t, solver)
        for i, t in enumerate(elapsed)
    ]


def test_no_estimate_before_the_warm_iterations_needed() -> None:
    log = _log(UR3_10X35)
    assert pace_estimate(log[:WARM_ITERATIONS_NEEDED]) is None
    assert pace_estimate(log[: WARM_ITERATIONS_NEEDED + 1]) is not None


def test_time_left_is_the_expected_iterations_left_at_the_median_warm_pace() -> None:
    estimate = pace_estimate(_log((10.0, 16.6, 19.4, 21.7)))  # warm: 6.6, 2.8, 2.3 s
    assert estimate is not None
    assert estimate.per_iteration == pytest.approx(2.8)  # the median: 6.6 s does not pull it
    assert estimate.remaining == pytest.approx((EXPECTED_OUTER_ITERATIONS - 3) * 2.8)
    assert estimate.total == pytest.approx(21.7 + estimate.remaining)


def test_the_ur3_run_is_revised_to_within_2x_of_its_time() -> None:
    estimate = pace_estimate(_log(UR3_10X35[:4]))
    assert estimate is not None
    assert 0.5 < estimate.total / UR3_10X35[-1] < 2.0
    assert 0.9 < estimate.total / UR3_10X35[-1] < 1.1  # as measured: 223 s for 233 s


def test_past_the_expected_count_a_few_iterations_are_still_expected() -> None:
    elapsed = tuple(10.0 + 2.0 * i for i in range(EXPECTED_OUTER_ITERATIONS + 3))
    estimate = pace_estimate(_log(elapsed))
    assert estimate is not None
    assert estimate.remaining == pytest.approx(AT_LEAST_LEFT * 2.0)


def test_missing_reports_spread_their_gap_and_other_solvers_are_ignored() -> None:
    log = _log((10.0, 12.0, 14.0, 16.0, 18.0))
    gappy = [log[0], log[1], log[4]]  # a front end that got iterations 0, 1 and 4
    estimate = pace_estimate([*_log((0.1, 0.2), solver="fatrop"), *gappy])
    assert estimate is not None
    assert estimate.per_iteration == pytest.approx(2.0)
    assert estimate.done == 4


def test_a_new_iteration_0_starts_the_pace_again() -> None:
    first = _log((5.0, 6.0, 7.0, 8.0, 9.0))
    assert pace_estimate([*first, *_log((50.0, 60.0))]) is None


def test_moved_much_is_a_factor_either_way() -> None:
    assert not moved_much(100.0, 190.0)
    assert moved_much(100.0, 210.0)
    assert moved_much(100.0, 45.0)


def test_the_batch_prints_the_revision_once_and_again_only_when_it_doubles() -> None:
    out = io.StringIO()
    printer = ProgressPrinter(Console(file=out, width=120), interval=0.0)
    printer(StagePhase(Stage.CODESIGN, "solving", solver="decomposed"))
    slow_end = (*UR3_10X35[:6], 400.0, 600.0)  # two iterations far slower than the rest
    for report in _log(slow_end):
        printer(StageIteration(Stage.CODESIGN, report))
    paced = [line for line in out.getvalue().splitlines() if "left (pace of" in line]
    assert len(paced) == 2, out.getvalue()
    assert paced[0].startswith("codesign: about 26 s left (pace of outer iterations 1-3:")


def test_iteration_0_paces_the_whole_once_half_of_its_tasks_are_solved() -> None:
    assert first_iteration_estimate(4, 10, 30.0) is None, "4 of 10: below half"
    assert first_iteration_estimate(1, 3, 5.0) is None, "too few tasks to pace"
    assert first_iteration_estimate(10, 10, 50.0) is None, "iteration 0 is over"
    estimate = first_iteration_estimate(5, 10, 30.0)
    assert estimate is not None
    assert estimate.total == pytest.approx(60.0 * WHOLE_OVER_FIRST)
    assert estimate.remaining == pytest.approx(60.0 * WHOLE_OVER_FIRST - 30.0)


MEASURED_FIRST_ROUNDS = (
    # (run, tasks, solved when half were, s since the co-design started then, whole co-design
    # s): decomposed on 2 workers, idle, 2026-12-25 (docs/decisions.md, "The estimate from half
    # of iteration 0's tasks")
    ("arm3_paper 20 x 35", 20, 12, 1.8, 4.1),
    ("arm3_paper 50 x 35", 50, 26, 2.1, 7.2),
    ("arm6_paper 10 x 25", 10, 5, 15.1, 37.3),
    ("arm6_paper 20 x 35", 20, 11, 9.7, 42.5),
    ("kinova 10 x 35", 10, 5, 63.9, 238.7),
    ("tiago-arm 10 x 35", 10, 5, 53.8, 185.7),
    ("ur3 10 x 35", 10, 5, 28.6, 67.9),
    ("xarm7 10 x 35", 10, 5, 83.5, 383.3),
    ("z1 10 x 35", 10, 5, 11.0, 82.1),
)


@pytest.mark.parametrize(("run", "tasks", "solved", "elapsed", "whole"), MEASURED_FIRST_ROUNDS)
def test_the_first_rounds_pace_lands_within_2x_of_each_measured_run(
    run: str, tasks: int, solved: int, elapsed: float, whole: float
) -> None:
    assert first_iteration_estimate(math.ceil(tasks / 2) - 1, tasks, elapsed) is None
    estimate = first_iteration_estimate(solved, tasks, elapsed)
    assert estimate is not None
    assert 0.5 <= estimate.total / whole <= 2.0, f"{run}: {estimate.total:.0f} against {whole}"


def _tasks(done: int, total: int = 10) -> StageProgress:
    return StageProgress(Stage.CODESIGN, done, total, TASKS_AT_TRIAL_DESIGN, within_iteration=True)


def test_the_batch_prints_iteration_0s_pace_once_before_the_outer_table() -> None:
    out = io.StringIO()
    printer = ProgressPrinter(Console(file=out, width=160), interval=0.0)
    printer(StagePhase(Stage.CODESIGN, "solving", solver="decomposed"))
    for done in range(1, 11):
        printer(_tasks(done))
    paced = [line for line in out.getvalue().splitlines() if "left (pace of" in line]
    assert len(paced) == 1, out.getvalue()
    assert "pace of the first outer iteration: 5 of 10 tasks in" in paced[0]
    for report in _log(UR3_10X35[:2]):
        printer(StageIteration(Stage.CODESIGN, report))
    printer(_tasks(5))  # tasks of outer iteration 2: no first-iteration pace any more
    assert sum("pace of the first" in line for line in out.getvalue().splitlines()) == 1
