"""Study points on the worker pool: the same points as one after another, in point order, both
with this process solving beside the workers (batch) and with every point on a worker (the
app's study process); a cancel keeps the points that finished."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from sessions import RunStatus, default_session, open_store, with_overrides
from sessions.runs.studies import StudyKind, StudyPoint, run_study

SPEC = with_overrides(default_session("quick"), tasks=3, points=12)
VALUES = (1.0, 10.0, 100.0)
SAME = 1e-9
"""Relative tolerance between a point solved on a worker and in this process."""


@pytest.fixture(scope="module")
def sequential():
    return run_study(SPEC, StudyKind.W_T, values=VALUES, workers=1)


def assert_same_point(pooled: StudyPoint, alone: StudyPoint) -> None:
    assert (pooled.value, pooled.status, pooled.iterations) == (
        alone.value,
        alone.status,
        alone.iterations,
    )
    for field in ("motor_mass", "gear_ratio", "mean_energy", "mean_duration", "mean_cost"):
        np.testing.assert_allclose(
            getattr(pooled, field), getattr(alone, field), rtol=SAME, err_msg=field
        )


@pytest.mark.parametrize("solve_here", [True, False], ids=["beside-workers", "all-on-workers"])
def test_pooled_points_equal_the_sequential_ones_in_point_order(sequential, solve_here) -> None:
    arrived: list[float] = []
    pooled = run_study(
        SPEC,
        StudyKind.W_T,
        values=VALUES,
        workers=2,
        solve_here=solve_here,
        on_point=lambda done, total, point: arrived.append(point.value),
    )
    assert sorted(arrived) == sorted(VALUES), "every point streamed once"
    assert [p.value for p in pooled.points] == list(VALUES)
    assert all(p.status == "converged" for p in sequential.points)
    for here, alone in zip(pooled.points, sequential.points, strict=True):
        assert_same_point(here, alone)


@pytest.mark.parametrize("solve_here", [True, False], ids=["beside-workers", "all-on-workers"])
def test_cancel_mid_study_keeps_the_finished_points(tmp_path: Path, solve_here) -> None:
    """N_t 1 and 30 on two workers: the 1-task point finishes while the 30-task one is still
    being built or solved; the cancel fires as the first point arrives."""
    cancelled_at: list[float] = []

    def first_point(done: int, total: int, point: StudyPoint) -> None:
        cancelled_at.append(time.monotonic())

    with open_store(tmp_path / "study.sqlite") as store:
        result = run_study(
            SPEC,
            StudyKind.N_T,
            values=(1.0, 30.0),
            store=store,
            workers=2,
            solve_here=solve_here,
            on_point=first_point,
            cancel=lambda: bool(cancelled_at),
        )
        ended = time.monotonic()
        run = store.list_runs()[-1]
        stages = store.load_run(run.run_id, arrays=False).stages
    finished = [p for p in result.points if p.status == "converged"]
    assert [p.value for p in finished] == [1.0], "the finished point is kept"
    assert all(p.value == 30.0 and p.status == "cancelled" for p in result.points[1:])
    assert run.status is RunStatus.CANCELLED
    assert "study:nt:1" in {stage.name for stage in stages}, "and stored"
    print(
        f"\nstudy cancel ({'beside' if solve_here else 'on workers'}): "
        f"{ended - cancelled_at[0]:.2f} s"
    )
