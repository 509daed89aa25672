"""The problem-size bound: estimates, the refuse/warn policy, and the hooks that run it first."""

from __future__ import annotations

import dataclasses
import time

import pytest

from codesign.errors import TaskError
from codesign.ocp.size import (
    MAX_TASK_POINTS,
    REFUSE_SHARE,
    WARN_SHARE,
    ProblemSize,
    available_memory,
    check_size,
    estimate_size,
    largest_task_points,
)
from sessions import default_session, open_store, with_overrides
from sessions.runs.inputs import check_session_size, problem_inputs
from sessions.runs.session_size import session_size
from sessions.runs.studies import StudyKind, check_study_size, run_study

PAPER = ProblemSize(tasks=50, points=35, joints=3)
"""The bundled arm3_paper co-design: 436 MB measured in the calibration."""


def test_estimate_matches_the_calibration_it_was_fitted_to() -> None:
    # measured: arm3 fatrop 50 x 35 peaked at 435 MB, 50 x 70 at 721 MB; ipopt 20 x 35 at 509 MB
    assert estimate_size(PAPER).memory == pytest.approx(435e6, rel=0.05)
    assert estimate_size(dataclasses.replace(PAPER, points=70)).memory == pytest.approx(
        721e6, rel=0.05
    )
    ipopt = ProblemSize(tasks=20, points=35, joints=3, solver="ipopt")
    assert estimate_size(ipopt).memory == pytest.approx(509e6, rel=0.05)


def test_fatrop_time_matches_its_calibration() -> None:
    # measured on 2026-12-18 with the saved solver loaded: 20 x 35 4.6 s, 50 x 35 15.5 s,
    # 50 x 70 40.0 s (docs/decisions.md, "Calibration")
    assert estimate_size(dataclasses.replace(PAPER, tasks=20)).wall_time == pytest.approx(
        4.6, rel=0.15
    )
    assert estimate_size(PAPER).wall_time == pytest.approx(15.5, rel=0.15)
    assert estimate_size(dataclasses.replace(PAPER, points=70)).wall_time == pytest.approx(
        40.0, rel=0.15
    )


def test_more_joints_solver_ipopt_and_parallel_copies_cost_more() -> None:
    base = estimate_size(PAPER)
    assert estimate_size(dataclasses.replace(PAPER, joints=6)).memory > base.memory
    assert estimate_size(dataclasses.replace(PAPER, solver="ipopt")).memory > base.memory
    doubled = estimate_size(dataclasses.replace(PAPER, copies=2))
    assert doubled.memory == pytest.approx(2 * base.memory)


def test_a_moderate_size_is_accepted_silently() -> None:
    check = check_size(PAPER, available=16e9)
    assert check.warning == ""
    assert check.available == 16e9


def test_a_size_in_the_warn_band_warns_with_what_to_lower() -> None:
    memory = estimate_size(PAPER).memory
    available = memory / ((WARN_SHARE + REFUSE_SHARE) / 2)  # the estimate is 37.5 % of it
    check = check_size(PAPER, available=available)
    assert check.warning.startswith("large problem: N_t=50 x N_p=35")
    assert "Transcription.points to at most" in check.warning  # the engine's names
    assert "\n" not in check.warning


def test_above_the_refuse_share_is_refused_in_one_line_with_estimate_machine_and_fix() -> None:
    memory = estimate_size(PAPER).memory
    with pytest.raises(TaskError) as raised:
        check_size(PAPER, available=memory / (REFUSE_SHARE * 1.1))
    text = str(raised.value)
    assert "\n" not in text
    assert "needs about 436 MB" in text
    assert "available" in text and "50%" in text
    assert "lower the number of tasks to at most" in raised.value.hint


def test_the_suggested_limit_is_accepted_and_one_more_task_refused() -> None:
    available = 2e9
    room = largest_task_points(PAPER, available, REFUSE_SHARE)
    fitting = dataclasses.replace(PAPER, tasks=room // PAPER.points)
    check_size(fitting, available=available)
    with pytest.raises(TaskError):
        check_size(dataclasses.replace(fitting, tasks=fitting.tasks + 1), available=available)


def test_absurd_sizes_are_refused_even_with_memory_to_spare() -> None:
    huge = ProblemSize(tasks=1, points=MAX_TASK_POINTS + 1, joints=3)
    with pytest.raises(TaskError, match="refused on any machine"):
        check_size(huge, available=1e15)


def test_non_positive_dimensions_are_refused() -> None:
    with pytest.raises(TaskError, match="N_p must be at least 1"):
        check_size(ProblemSize(tasks=5, points=0, joints=3), available=16e9)


def test_available_memory_reads_this_machine() -> None:
    free = available_memory()
    assert free is not None and 1e8 < free < 1e14


def test_multistart_counts_the_starts_running_beside_the_first() -> None:
    spec = default_session()
    full = dataclasses.replace(spec.solver, multistart=4, multistart_points=0)
    spec = dataclasses.replace(spec, solver=full)
    assert session_size(spec, 3, workers=2).copies == 3
    assert session_size(spec, 3, workers=1).copies == 1
    one = dataclasses.replace(default_session().solver, multistart=1)
    assert session_size(dataclasses.replace(spec, solver=one), 3, workers=8).copies == 1


def test_screened_starts_leave_the_full_codesign_alone_in_memory() -> None:
    """Four starts screened at 12 points, then one refined in full: one full copy in memory."""
    spec = default_session()
    screened = dataclasses.replace(spec.solver, multistart=4, multistart_points=12)
    spec = dataclasses.replace(spec, solver=screened)
    assert session_size(spec, 3, workers=2).copies == 1


@pytest.mark.parametrize(("tasks", "points"), [(100_000, None), (None, 100_000)])
def test_the_engine_refuses_before_generating_tasks_or_building(
    tasks: int | None, points: int | None
) -> None:
    spec = with_overrides(default_session(), tasks=tasks, points=points)
    started = time.perf_counter()
    with pytest.raises(TaskError, match="problem too large"):
        check_session_size(spec)
    with pytest.raises(TaskError, match="problem too large"):
        problem_inputs(spec)  # the backstop every front end goes through
    assert time.perf_counter() - started < 2.0, "100000 tasks would take longer to generate"


def test_a_study_with_one_too_large_point_is_refused_before_any_point_runs(tmp_path) -> None:
    spec = with_overrides(default_session("quick"), tasks=2)
    values = (12, 20, 400_000)
    with pytest.raises(TaskError, match=r"study np, the point 400000: problem too large"):
        check_study_size(spec, StudyKind.N_P, values, workers=1)
    with open_store(tmp_path / "study.sqlite") as store:
        with pytest.raises(TaskError, match="the study's N_p values to at most"):
            run_study(spec, StudyKind.N_P, values=values, store=store, workers=1)
        assert store.list_runs() == [], "no point may start (nor a run be recorded)"


def test_a_study_counts_its_parallel_points() -> None:
    spec = default_session()  # 50 tasks, 35 points: 436 MB a point
    memory = estimate_size(PAPER).memory
    available = 3 * memory  # one point fits (33 %), two at once do not (67 %)
    check_study_size(spec, StudyKind.W_T, (1.0, 10.0), workers=1, available=available)
    with pytest.raises(TaskError, match="2 at once"):
        check_study_size(spec, StudyKind.W_T, (1.0, 10.0), workers=2, available=available)
