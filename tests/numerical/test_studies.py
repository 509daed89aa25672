"""Studies: a tiny w_t sweep on the local pool and on a real Dask cluster; store streaming."""

from __future__ import annotations

from pathlib import Path

import pytest
from dask import distributed

from sessions import default_session, open_store, with_overrides
from sessions.runs.studies import StudyKind, run_study, study_csv

VALUES = (1.0, 10.0, 100.0)


@pytest.fixture(scope="module")
def spec():
    return with_overrides(default_session("quick"), tasks=2)


@pytest.fixture(scope="module")
def local_result(spec):
    return run_study(spec, StudyKind.W_T, values=VALUES, workers=2)


def test_local_pool_runs_every_point(local_result) -> None:
    assert [p.value for p in local_result.points] == list(VALUES)
    assert all(p.status == "converged" for p in local_result.points)
    # a higher price on time buys shorter tasks (Fig. 8's trend)
    durations = [p.mean_duration for p in local_result.points]
    assert durations[0] > durations[-1]


def test_dask_cluster_gives_the_same_results(spec, local_result) -> None:
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        host="127.0.0.1",
        dashboard_address=None,
        processes=True,
    ) as cluster:
        on_dask = run_study(spec, StudyKind.W_T, values=VALUES, cluster=cluster.scheduler_address)
    for here, there in zip(local_result.points, on_dask.points, strict=True):
        assert there.value == here.value
        assert there.mean_cost == pytest.approx(here.mean_cost, rel=1e-9)
        assert there.gear_ratio == pytest.approx(here.gear_ratio, rel=1e-9)


def test_points_stream_into_the_store_and_reruns_skip_them(spec, tmp_path: Path) -> None:
    store_path = tmp_path / "study.sqlite"
    seen = []
    with open_store(store_path) as store:
        first = run_study(
            spec,
            StudyKind.W_T,
            values=VALUES[:2],
            store=store,
            workers=1,
            on_point=lambda done, total, point: seen.append((done, total)),
        )
        assert seen == [(1, 2), (2, 2)]
        again = run_study(spec, StudyKind.W_T, values=VALUES, store=store, workers=1)
    assert [p.reused for p in again.points] == [True, True, False]
    assert again.points[0].mean_cost == first.points[0].mean_cost
    csv = study_csv(again)
    assert csv.splitlines()[0].startswith("value,status,iterations,motor_mass_kg_base_yaw")
    assert len(csv.splitlines()) == 4
