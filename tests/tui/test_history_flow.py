"""History: what each run was started with, one run's stored results, two runs compared
(real co-designs, stored by the pipeline in a real SQLite store)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from unittest.mock import ANY

from textual.widgets import DataTable, Input, Label, Static

from app.dialogs.confirm_dialog import ConfirmDialog
from app.dialogs.note_dialog import NoteDialog
from app.main import CodesignApp
from sessions import RunStatus, load_session, open_store, store_path_for, with_overrides
from sessions.runs.pipeline import Stage, run_pipeline
from sessions.runs.run_diff import selected_parts
from sessions.runs.run_records import run_settings
from sessions.runs.studies import StudyKind, run_study
from tests.tui.fake_runner import FakeRunner

ONLY_CODESIGN = (Stage.COMPARE, Stage.SELECT, Stage.SIMULATE, Stage.BOM)
NO_CHECKS = (Stage.COMPARE, Stage.SIMULATE, Stage.BOM)


async def test_history_marks_a_study_run(quick_session: Path) -> None:
    """A w_t study's run was listed like a pipeline run (with the session's w_t): its Note
    says "study w_t, 2 points" and its w_t reads "varied"; the table fits 80 columns."""
    spec = with_overrides(load_session(quick_session), tasks=1)
    with open_store(store_path_for(quick_session)) as store:
        run_pipeline(spec, store=store, skip=ONLY_CODESIGN, workers=1)
        result = run_study(spec, StudyKind.W_T, values=(1.0, 100.0), store=store, workers=1)
    assert len(result.points) == 2 and result.run_id == 2
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("7")
        await pilot.pause()
        runs = app.screen.query_one("#history-runs", DataTable)
        assert runs.row_count == 2
        study, pipeline = (runs.get_row_at(k) for k in range(2))  # newest first
        headers = [column.label.plain for column in runs.columns.values()]
        assert study[headers.index("Note")] == "study w_t, 2 points"
        assert study[headers.index("w_t")] == "varied"
        assert pipeline[headers.index("Note")] == "" and pipeline[headers.index("w_t")] == "10"
        assert runs.max_scroll_x == 0, f"history table is {runs.virtual_size.width} wide"


def test_settings_of_a_stored_text_the_parser_refuses() -> None:
    text = (
        '[robot]\nurdf = "/gone/my_arm.urdf"\n[tasks]\ngenerate = { count = 5 }\n'
        "[transcription]\npoints = 20\n[weights]\nw_t = 3.0\n"
    )
    settings = run_settings(text)
    assert (settings.robot, settings.tasks, settings.points, settings.w_t) == (
        "my_arm.urdf",
        5,
        20,
        3.0,
    )
    assert run_settings("not toml [").robot == "?"


async def test_history_shows_settings_results_and_compares_every_setting_and_the_parts(
    quick_session: Path,
) -> None:
    """Two real runs (co-design and selection): the quick session at w_t 10 with a heavier
    payload, a narrower ratio bound and one motor family, then as it is at w_t 100 (that way
    round the newest converges; at w_t 100 the heavier one ended "acceptable"). The list shows
    what each was started with, Enter shows the newest's stored results, and the comparison
    lists every setting that differs (issue 27: it listed robot, N_t, N_p, w_t only, so it
    showed no difference at all, and it was capped at 16 rows) and the selected parts per
    joint. (One pair of runs and one app for what took two of each.)"""
    spec = load_session(quick_session)
    heavier = replace(
        spec,
        robot=replace(spec.robot, payload_mass=spec.robot.payload_mass + 0.25),
        design=replace(spec.design, gear_ratio_bounds=(2.0, 80.0)),
        catalogue=replace(spec.catalogue, motor_families=("EC 45 flat",)),
    )
    with open_store(store_path_for(quick_session)) as store:
        for run_spec in (heavier, with_overrides(spec, w_t=100.0)):
            outcome = run_pipeline(run_spec, store=store, skip=NO_CHECKS, workers=1)
            assert outcome.codesign is not None
        assert outcome.codesign.converged
        joints = outcome.inputs.robot.joint_names
        parts = [selected_parts(store.load_run(k, arrays=False)) for k in (2, 1)]
        design = store.load_run(2, arrays=False).stage("codesign").summary["design"]
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(160, 48)) as pilot:
        await pilot.pause()
        await pilot.press("7")
        screen = app.screen
        runs = screen.query_one("#history-runs", DataTable)
        assert runs.row_count == 2
        newest = runs.get_row_at(0)
        assert newest[3:7] == ["arm3", "2", "12", "100"], "robot, N_t, N_p, w_t"
        assert runs.get_row_at(1)[6] == "10"
        await pilot.press("enter")  # the runs list has the focus as the tab opens
        await pilot.pause()
        title = str(screen.query_one("#history-detail-title", Label).render())
        assert "arm3, N_t 2, N_p 12, w_t 100" in title
        summary = str(screen.query_one("#history-summary", Static).render())
        assert "Co-design: converged" in summary
        first_joint = design[0]
        assert f"{first_joint['joint']}: motor {first_joint['motor_mass_kg']:.3g} kg" in summary
        assert "Tasks of the co-design:" in summary
        await pilot.press("7", "m", "down", "c")  # Enter showed the run in Results
        await pilot.pause()
        compared = screen.query_one("#history-compare", DataTable)
        rows = {row[0]: row for row in map(compared.get_row_at, range(compared.row_count))}
        assert rows["w_t, J/s"][1:] == ["100", "10", "-90.0 %"]
        assert rows["N_t"][1:] == ["2", "2", ""]
        assert f"{first_joint['joint']}: gear ratio" in rows
        payload = spec.robot.payload_mass
        assert rows["robot.payload_mass"][1:] == [f"{payload:.4g}", f"{payload + 0.25:.4g}", ANY]
        assert rows["design.gear_ratio_bounds"][1:3] == ["[1.0, 100.0]", "[2.0, 80.0]"]
        assert rows["catalogue.motor_families"][1:] == ["[] (none)", "[EC 45 flat]", "differs"]
        for joint in joints:
            assert rows[f"{joint}: selected parts"][1:3] == [
                parts[0].get(joint, "no candidate"),
                parts[1].get(joint, "no candidate"),
            ]
        assert any(parts), "a run selected parts"
        assert not screen.query_one("#history-stages", DataTable).display
        assert compared.row_count > 16
        assert compared.size.height == compared.row_count + 1, "every row shown at once"
        await pilot.resize_terminal(64, 24)  # narrower than the table at its natural widths
        await pilot.press("c")
        await pilot.pause()
        compared = app.screen.query_one("#history-compare", DataTable)
        widths = sum(column.get_render_width(compared) for column in compared.columns.values())
        assert widths <= app.screen.size.width - 2, f"Change in view at 64 columns: {widths}"
        narrow = [compared.get_row_at(i) for i in range(compared.row_count)]
        assert [row[1:] for row in narrow] == [row[1:] for row in rows.values()]


async def test_history_names_annotates_and_deletes_runs(quick_session: Path) -> None:
    """a names or annotates the highlighted run (its Note), d deletes it after asking; a run
    still running is not deleted (issue 27: History could neither)."""
    text = quick_session.read_text()
    with open_store(store_path_for(quick_session)) as store:
        for status in (RunStatus.FINISHED, RunStatus.CANCELLED, RunStatus.RUNNING):
            run_id = store.start_run(text, "quick")
            if status is not RunStatus.RUNNING:
                store.finish_run(run_id, status)
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.press("7")
        runs = app.screen.query_one("#history-runs", DataTable)
        assert runs.row_count == 3
        await pilot.press("d")  # the newest, still running
        await pilot.pause()
        assert not isinstance(app.screen, ConfirmDialog)
        assert "still running" in app.notification_log[-1].message
        await pilot.press("down", "a")
        dialog = app.screen
        assert isinstance(dialog, NoteDialog)
        dialog.query_one("#note-input", Input).value = "heavier  payload"
        await pilot.press("enter")
        await pilot.pause()
        assert runs.get_row_at(1)[-1] == "heavier payload"
        assert runs.cursor_row == 1, "the cursor stays on the run"
        await pilot.press("d")
        assert isinstance(app.screen, ConfirmDialog)
        assert "Run 2 (heavier payload), cancelled" in str(
            app.screen.query_one("#confirm-message", Static).render()
        )
        await pilot.press("y")
        await pilot.pause()
        assert runs.row_count == 2
    with open_store(store_path_for(quick_session)) as store:
        listed = {run.run_id: run for run in store.list_runs()}
    assert sorted(listed) == [1, 3], "run 2 deleted, the running one kept"
