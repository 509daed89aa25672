"""The whole pipeline on the quick session: every stage, the store, skipping and cancelling."""

from __future__ import annotations

import multiprocessing
import threading
import time
from pathlib import Path

import pytest

from codesign.parallel import WorkerPool
from codesign.solvers.native import native_enabled
from codesign.studies.compare import Case
from sessions import RunStatus, default_session, open_store, with_overrides
from sessions.runs.batch_outputs import build_summary
from sessions.runs.pipeline import (
    Stage,
    StageFinished,
    StageProgress,
    StageStatus,
    run_pipeline,
)


@pytest.fixture(scope="module")
def spec():
    return with_overrides(default_session("quick"), tasks=2)


def test_every_stage_runs_and_is_committed(spec, tmp_path: Path) -> None:
    events = []
    with open_store(tmp_path / "run.sqlite") as store:
        outcome = run_pipeline(
            spec, store=store, skip={Case.SINGLE_TASK}, workers=1, on_event=events.append
        )
        stored = store.load_run(outcome.run_id)
    assert outcome.status is RunStatus.FINISHED
    assert [stage.name for stage in stored.stages] == [s.value for s in Stage]
    assert [case.case for case in outcome.comparison.cases] == [
        Case.BASELINE,
        Case.BASELINE_TO,
        Case.CODESIGN,
    ]
    assert outcome.selection is not None and outcome.selection.winner is not None
    labels = [label for label, _ in outcome.simulations]
    assert labels[0].startswith("co-design") and labels[1].startswith("selected parts")
    assert outcome.simulation is outcome.simulations[1][1]
    assert "bom.csv" in stored.files and stored.files["bom.csv"] == outcome.bom_csv
    assert stored.stage("codesign").arrays["q"].shape == (2, 12, 3)
    finished = [event.stage for event in events if isinstance(event, StageFinished)]
    assert finished == list(Stage)


def test_cancelling_keeps_the_finished_stages(spec, tmp_path: Path) -> None:
    finished: list[Stage] = []

    def record(event) -> None:
        if isinstance(event, StageFinished):
            finished.append(event.stage)

    with open_store(tmp_path / "run.sqlite") as store:
        outcome = run_pipeline(
            spec, store=store, workers=1, on_event=record, cancel=lambda: bool(finished)
        )
        stored = store.load_run(outcome.run_id)
    assert outcome.status is RunStatus.CANCELLED
    assert [stage.name for stage in stored.stages] == ["codesign"]
    assert stored.info.status is RunStatus.CANCELLED


def test_multistart_keeps_the_cheapest_start_and_reports_the_spread(spec, tmp_path) -> None:
    import dataclasses

    multi = dataclasses.replace(spec, solver=dataclasses.replace(spec.solver, multistart=3))
    skip = {Stage.COMPARE, Stage.SELECT, Stage.SIMULATE, Stage.BOM}
    with open_store(tmp_path / "run.sqlite") as store:
        outcome = run_pipeline(multi, store=store, skip=skip, workers=1)
        summary = store.load_run(outcome.run_id).stage("codesign").summary["multistart"]
    assert summary["starts"] == 3
    assert summary == build_summary(outcome)["multistart"], "the same rows in both"
    costs = [start["cost"] for start in summary["designs"] if start["usable"]]
    assert outcome.codesign.total_cost == pytest.approx(min(costs))
    assert summary["worst_over_best"] == pytest.approx(max(costs) / min(costs))


def test_the_first_codesign_of_a_robot_says_it_compiles(spec, tmp_path, monkeypatch) -> None:
    """With an empty C cache the stage functions are compiled, and the run says so first."""
    monkeypatch.setenv("CODESIGN_CACHE_DIR", str(tmp_path / "cache"))
    spec = with_overrides(spec, points=9)  # a shape no other test has compiled in this process
    later = [Stage.COMPARE, Stage.SELECT, Stage.SIMULATE, Stage.BOM]

    def messages() -> list[str]:
        events: list = []
        run_pipeline(spec, skip=later, workers=1, on_event=events.append)
        return [e.message for e in events if isinstance(e, StageProgress)]

    if not native_enabled():
        pytest.skip("no C compiler")
    assert any("compiling the stage functions" in m for m in messages())
    assert list((tmp_path / "cache").glob("codesign_stages_*.so"))
    assert not any("compiling" in m for m in messages())  # cached now


def test_stages_share_the_runs_pool_and_report_typed_outcomes(spec, tmp_path: Path) -> None:
    """Every stage runs its units on the one pool passed in (no other worker process appears),
    and the stage rows of summary.json are the same whether read from the store or the run."""
    seen: set[int] = set()
    running = threading.Event()

    def sample() -> None:
        while running.is_set():
            seen.update(child.pid for child in multiprocessing.active_children())
            time.sleep(0.01)

    with WorkerPool(2) as pool, open_store(tmp_path / "run.sqlite") as store:
        pool.start()
        workers = {child.pid for child in multiprocessing.active_children()}
        assert len(workers) == 2
        running.set()
        sampler = threading.Thread(target=sample)
        sampler.start()
        try:
            outcome = run_pipeline(spec, store=store, pool=pool)
        finally:
            running.clear()
            sampler.join()
        stored = store.load_run(outcome.run_id, arrays=False)
    assert outcome.status is RunStatus.FINISHED
    assert seen and seen <= workers
    assert all(isinstance(report.status, StageStatus) for report in outcome.stages)
    from_run = build_summary(outcome)["stages"]
    assert from_run == build_summary(outcome, stored=stored)["stages"]
    assert from_run["select"]["iterations"] > 0 and from_run["compare"]["iterations"] > 0
