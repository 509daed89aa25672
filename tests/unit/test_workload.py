"""The bounds on repeated work (validation tasks, multistart, study points, selection designs):
refused above a cap or a time limit before anything is built, the key and time estimate named."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import pytest

from catalogues import load_catalogue
from catalogues.errors import CatalogueError
from codesign.errors import TaskError
from codesign.ocp.size import ProblemSize
from codesign.ocp.workload import (
    MAX_MULTISTART,
    MAX_REPEATED_WALL_TIME,
    MAX_STUDY_POINTS,
    MAX_VALIDATION_TASKS,
    Workload,
    check_workload,
    repeated_solve_time,
)
from sessions import default_session, with_overrides
from sessions.runs.inputs import check_session_size, problem_inputs
from sessions.runs.studies import StudyKind, check_study_size
from tests.helpers import DATA_DIR

ONE_TASK = ProblemSize(tasks=1, points=35, joints=3)


def test_a_count_within_its_cap_returns_its_rough_time_shared_by_the_workers() -> None:
    one = repeated_solve_time(ONE_TASK)
    assert 0.0 < one < repeated_solve_time(ONE_TASK, codesign=True)  # no fixed set-up cost
    workload = Workload("tasks.validation_count", 100, MAX_VALIDATION_TASKS, ONE_TASK)
    assert check_workload(workload, workers=2) == pytest.approx(100 * one / 2)


def test_a_count_above_its_cap_is_refused_naming_the_key_and_the_time() -> None:
    workload = Workload("solver.multistart", 1000, MAX_MULTISTART, ONE_TASK, codesigns=True)
    with pytest.raises(TaskError) as refused:
        check_workload(workload)
    message = refused.value.message
    assert message.startswith("too much work: solver.multistart = 1,000: 1,000 solves of N_t=1")
    assert "take roughly" in message and "above 100 is refused" in message
    assert refused.value.hint == "lower solver.multistart to at most 100"


def test_a_count_within_its_cap_but_taking_days_is_refused_with_what_fits() -> None:
    huge = ProblemSize(tasks=500, points=200, joints=6)
    workload = Workload("the study's nt values", 50, MAX_STUDY_POINTS, huge, codesigns=True)
    with pytest.raises(TaskError, match="above 4 days is refused") as refused:
        check_workload(workload)
    fitting = int(refused.value.hint.split("at most ")[1].split(",")[0])
    one = repeated_solve_time(huge, codesign=True)
    assert fitting * one <= MAX_REPEATED_WALL_TIME < (fitting + 1) * one


@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        ({"validate_tasks": 100_000}, "--validate-tasks/tasks.validation_count = 100,000"),
        ({"multistart": 1000}, "solver.multistart = 1,000"),
        ({"max_designs": 100_000}, "selection.max_designs = 100,000"),
    ],
)
def test_a_session_asking_too_much_is_refused_at_once(overrides: dict, key: str) -> None:
    spec = default_session("quick")
    if "validate_tasks" in overrides:
        spec = with_overrides(spec, **overrides)
    elif "multistart" in overrides:
        solver = dataclasses.replace(spec.solver, multistart=overrides["multistart"])
        spec = dataclasses.replace(spec, solver=solver)
    else:
        selection = dataclasses.replace(spec.selection, max_designs=overrides["max_designs"])
        spec = dataclasses.replace(spec, selection=selection)
    for check in (check_session_size, problem_inputs):
        started = time.perf_counter()
        with pytest.raises(TaskError, match="too much work: ") as refused:
            check(spec)
        assert time.perf_counter() - started < 2.0
        assert key in refused.value.message and "take roughly" in refused.value.message


def test_a_run_that_skips_selection_is_not_refused_for_its_designs() -> None:
    """1,000 tasks (a cluster run) with the selection skipped: its 256 designs x 1,000 tasks
    are no work of this run."""
    spec = with_overrides(default_session("quick"), tasks=1000)
    with pytest.raises(TaskError, match=r"selection\.max_designs"):
        check_session_size(spec)
    check_session_size(spec, selection=False)
    with pytest.raises(TaskError, match=r"selection\.max_designs"):
        problem_inputs(spec)
    assert len(problem_inputs(spec, selection=False).problem.tasks) == 1000


def test_a_study_with_too_many_values_is_refused_before_any_point() -> None:
    spec = default_session("quick")
    values = [1.0 + i for i in range(MAX_STUDY_POINTS + 1)]
    with pytest.raises(TaskError, match="the study's wt values = 1,001") as refused:
        check_study_size(spec, StudyKind.W_T, values, workers=1)
    assert "above 1,000 is refused" in refused.value.message
    check_study_size(spec, StudyKind.W_T, values[:20], workers=1)  # a normal study passes


@pytest.mark.parametrize(
    ("column", "value", "problem"),
    [
        ("nominal_voltage_V", "1e9", "1e9 is physically impossible (above 1000)"),
        ("nominal_voltage_V", "0", "0 is physically impossible"),
        ("no_load_speed_rpm", "5e7", "5e7 is physically impossible (above 1e+06)"),
        ("no_load_speed_rpm", "-10", "negative value -10"),
    ],
)
def test_a_physically_impossible_motor_cell_is_refused_with_row_and_column(
    tmp_path: Path, column: str, value: str, problem: str
) -> None:
    header, row = (DATA_DIR / "catalogues" / "user_motors.csv").read_text().splitlines()
    cells = dict(zip(header.split(","), row.split(","), strict=True))
    cells[column] = value
    path = tmp_path / "motors.csv"
    path.write_text(f"{header}\n{','.join(cells.values())}\n", encoding="utf-8")
    with pytest.raises(CatalogueError) as refused:
        load_catalogue(extra_files=[path])
    assert str(refused.value).startswith(f"{path}: row 2, column '{column}': {problem}")


def test_a_gearhead_efficiency_outside_0_100_percent_is_refused_with_row_and_column(
    tmp_path: Path,
) -> None:
    source = (DATA_DIR / "catalogues" / "user_gearheads.csv").read_text()
    path = tmp_path / "gearheads.csv"
    path.write_text(source.replace(",80,", ",180,"), encoding="utf-8")
    with pytest.raises(CatalogueError, match=r"row 2, column 'max_efficiency_pct': 180 %"):
        load_catalogue(extra_files=[path])
