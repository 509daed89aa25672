"""A past run reopens in Results and Selection (issue 16 item 14), History names each run's own
robot, and opening another session shows that session's latest stored run, or nothing.

The stored runs are the recorded real run (every stage, one task) written to a real SQLite store
with the pipeline's own summary functions; a second run is the same run stored as if started on
arm6, and a third one's selection found nothing feasible.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from textual.widgets import DataTable, Static, TabbedContent

from app.main import CodesignApp
from app.screens.main_screen import MainScreen
from app.widgets.studies_panel import NO_STUDY, StudiesPanel
from sessions import open_store, save_session, store_path_for
from sessions.runs.report import codesign_row, comparison_row, selection_row, simulation_row
from sessions.runs.studies import StudyKind, StudyPoint, StudyResult
from sessions.toml_io import dump_session
from tests.tui.fake_runner import FakeRunner, RecordedRun

REJECTION_REASONS = (
    "shoulder_pitch: peak joint torque 9.8 N·m exceeds GP 52 C",
    "shoulder_pitch: peak joint torque 9.9 N·m exceeds GP 42 C",
    "elbow_pitch: RMS joint torque 3.1 N·m exceeds GP 32 C",
)


def _store_recorded(store_path: Path, recorded: RecordedRun, *, robot: str = "arm3") -> int:
    """Store the recorded run's stages as the pipeline does; `robot` names the session's robot
    in the stored session text (the session's name stays)."""
    outcome = recorded.outcome
    inputs = outcome.inputs
    assert outcome.codesign is not None and outcome.comparison is not None
    assert outcome.selection is not None and outcome.simulation is not None
    spec = dataclasses.replace(
        inputs.spec, robot=dataclasses.replace(inputs.spec.robot, urdf=robot)
    )
    names = inputs.robot.joint_names
    points = outcome.codesign.tasks[0].timepts.size
    with open_store(store_path) as store:
        run_id = store.start_run(dump_session(spec), spec.name)
        for stage, status, summary in (
            ("codesign", outcome.codesign.status.value, codesign_row(inputs, outcome.codesign)),
            ("compare", "finished", comparison_row(outcome.comparison, names)),
            ("select", "finished", selection_row(outcome.selection, names)),
            ("simulate", "finished", simulation_row(outcome.simulation, points=points)),
        ):
            store.finish_stage(run_id, stage, status, 1.0, 1, summary)
        store.finish_run(run_id, "finished")
    return run_id


def _store_no_feasible(store_path: Path, recorded: RecordedRun) -> int:
    """A run whose selection rejected every combination."""
    outcome = recorded.outcome
    assert outcome.codesign is not None
    with open_store(store_path) as store:
        run_id = store.start_run(dump_session(outcome.inputs.spec), outcome.inputs.spec.name)
        summary = codesign_row(outcome.inputs, outcome.codesign)
        store.finish_stage(run_id, "codesign", "converged", 1.0, 1, summary)
        rejections = [
            {"joint": text.split(":")[0], "motor": "597974", "gearhead": "22308", "reason": text}
            for text in REJECTION_REASONS
        ]
        summary = {"ranked": [], "failed": [], "rejections": rejections, "relax": []}
        store.finish_stage(run_id, "select", "no_feasible_design", 1.0, 0, summary)
        store.finish_run(run_id, "finished")
    return run_id


@pytest.fixture
def stored_session(tmp_path: Path, recorded_run: RecordedRun) -> Path:
    """The recorded session with two stored runs: run 1 on arm3, run 2 stored as arm6."""
    session = tmp_path / "stored.toml"
    save_session(recorded_run.outcome.inputs.spec, session)
    store = store_path_for(session)
    assert _store_recorded(store, recorded_run) == 1
    assert _store_recorded(store, recorded_run, robot="arm6") == 2
    return session


def _text(screen: MainScreen, selector: str) -> str:
    return str(screen.query_one(selector, Static).render())


def _rows(table: DataTable) -> list[list[str]]:
    return [[str(cell) for cell in table.get_row_at(i)] for i in range(table.row_count)]


async def test_enter_on_history_reopens_a_run_in_results_and_selection(
    stored_session: Path, recorded_run: RecordedRun
) -> None:
    app = CodesignApp(stored_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("7")
        screen = app.screen
        assert isinstance(screen, MainScreen)
        runs = screen.query_one("#history-runs", DataTable)
        labels = [str(column.label) for column in runs.columns.values()]
        assert "Session" not in labels, "the session name hid which robot a run used"
        assert [row[3] for row in _rows(runs)] == ["arm6", "arm3"], "each run's own robot"
        await pilot.press("down", "enter")  # run 1
        await pilot.pause()
        assert screen.query_one(TabbedContent).active == "results"
        banner = _text(screen, "#results-banner")
        assert banner.startswith("Stored run 1 of ") and "arm3, N_t 1, N_p" in banner
        assert "l: latest run" in banner
        solve = recorded_run.outcome.codesign
        assert solve is not None and solve.design is not None
        design = _rows(screen.query_one("#results-design", DataTable))
        joints = recorded_run.outcome.inputs.robot.joint_names
        assert [row[0] for row in design] == list(joints)
        assert design[0][1] == f"{solve.design.motor_mass[0]:.3g}"
        tasks = _rows(screen.query_one("#results-tasks", DataTable))
        assert tasks[0][0] == solve.tasks[0].name
        assert tasks[0][1] == f"{solve.tasks[0].energy:.4g}"
        cases = _rows(screen.query_one("#results-cases", DataTable))
        assert len(cases) == len(recorded_run.outcome.comparison.cases)
        simulated = _rows(screen.query_one("#results-simulation", DataTable))
        assert simulated[0][0] == "median error" and len(simulated) == 2
        selection = recorded_run.outcome.selection
        assert selection is not None and selection.candidates
        await pilot.press("6")
        assert _text(screen, "#selection-banner") == banner
        status = _text(screen, "#selection-status")
        winner = selection.candidates[0]
        assert f"Rank 1: total cost {winner.total_cost:.4g}" in status
        assert winner.parts[0].motor.part_number in status
        shown: list[str] = []
        notify = app.notify
        app.notify = lambda message, **kwargs: shown.append(str(message))  # type: ignore[method-assign]
        await pilot.press("n")
        assert shown and "stored run keeps its ranking as text only" in shown[-1], shown
        app.notify = notify  # type: ignore[method-assign]
        await pilot.press("l")
        await pilot.pause()
        assert _text(screen, "#selection-banner").startswith("Stored run 2 of "), (
            "no run in this app yet: the latest is the newest stored one"
        )
        await pilot.press("f5")
        await app.workers.wait_for_complete()
        await pilot.pause()
        assert not screen.query_one("#results-banner", Static).display, "a live run: no banner"


async def test_opening_another_session_shows_its_own_latest_run(
    stored_session: Path, recorded_run: RecordedRun, tmp_path: Path
) -> None:
    other = tmp_path / "other" / "other.toml"
    other.parent.mkdir()
    save_session(recorded_run.outcome.inputs.spec, other)
    _store_no_feasible(store_path_for(other), recorded_run)
    with open_store(store_path_for(other)) as store:  # a study after it: not a pipeline run
        study = store.start_run(dump_session(recorded_run.outcome.inputs.spec), "other")
        store.finish_stage(study, "study:wt:1", "converged", 0.4, 40, {"mean_cost": 5.0})
        store.finish_run(study, "finished")
    empty = tmp_path / "empty" / "empty.toml"
    empty.parent.mkdir()
    save_session(recorded_run.outcome.inputs.spec, empty)
    app = CodesignApp(stored_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        screen = app.screen
        assert isinstance(screen, MainScreen)
        await pilot.press("f5")  # a live run of this session
        await app.workers.wait_for_complete()
        await pilot.pause()
        assert _text(screen, "#results-status").startswith("Run (not stored): finished")
        names = recorded_run.outcome.inputs.robot.joint_names
        point = StudyPoint(1.0, "converged", 40, 1.5, (0.3,) * 3, (20.0,) * 3, 5.0, 0.6, 11.0)
        screen.query_one(StudiesPanel).finished(StudyResult(StudyKind.W_T, names, (point,), 3))
        screen.open_path(other)
        await pilot.pause()
        assert _text(screen, "#results-banner").startswith("Stored run 1 of ")
        assert "Run (not stored)" not in _text(screen, "#results-status")
        selection = _text(screen, "#selection-status")
        assert selection.startswith("Selection ran and found no feasible design: all 3 ")
        assert "peak joint torque (2)" in selection and "RMS joint torque (1)" in selection
        assert _text(screen, "#studies-progress") == NO_STUDY, "the other session's study"
        assert screen.query_one("#studies-table", DataTable).row_count == 0
        screen.open_path(empty)
        await pilot.pause()
        assert not screen.query_one("#results-banner", Static).display
        assert _text(screen, "#results-status").startswith("No results yet")
        assert screen.query_one("#results-design", DataTable).row_count == 0
