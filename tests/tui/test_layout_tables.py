"""Summary rows stay on screen: the tasks' mean and the simulation's median rel. error are
pinned under the header of their (16-row) tables while 20 task rows scroll."""

from __future__ import annotations

from dataclasses import replace

from textual.widgets import DataTable

from app.main import CodesignApp
from app.widgets.results_panel import ResultsPanel
from sessions.runs.pipeline import PipelineOutcome
from tests.tui.fake_runner import FakeRunner, RecordedRun

COPIES = 20


def _twenty_tasks(outcome: PipelineOutcome) -> PipelineOutcome:
    """The recorded one-task run with its task listed 20 times (a real result, more rows)."""
    assert outcome.codesign is not None and outcome.simulation is not None
    solve = outcome.codesign
    tasks = tuple(replace(solve.tasks[0], name=f"task {k + 1}") for k in range(COPIES))
    report = outcome.simulation
    simulated = tuple(replace(report.tasks[0], name=f"task {k + 1}") for k in range(COPIES))
    return replace(
        outcome,
        codesign=replace(solve, tasks=tasks),
        simulation=replace(report, tasks=simulated),
    )


def _visible_lines(table: DataTable) -> list[str]:
    return [table.render_line(y).text for y in range(table.region.height)]


async def test_twenty_tasks_keep_their_summary_rows_in_view_and_fit_80_columns(
    recorded_run: RecordedRun,
) -> None:
    """At 80x24 with 20 tasks: the summary rows stay pinned while the task rows scroll, and the
    task, Table I and simulation tables need no horizontal scroll (their last column was cut).
    Then, in the same app, a design at both bounds (the marks made the design table 91
    columns wide): short marks, the initial design in the title; arm6's joint names are no
    longer than arm3's. (One app for all: an app start each cost ~2 s of CPU.)"""
    from tests.tui.test_results_warnings import doctored

    app = CodesignApp(recorded_run.session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("5")
        panel = app.screen.query_one(ResultsPanel)
        panel.show(_twenty_tasks(recorded_run.outcome))
        await pilot.pause()
        for table_id in ("#results-tasks", "#results-cases", "#results-simulation"):
            table = panel.query_one(table_id, DataTable)
            assert table.max_scroll_x == 0, f"{table.id} is {table.virtual_size.width} wide"
        title = panel.query_one("#results-plot-title")
        assert "selected parts" in "".join(_visible_lines(title)), "the source list wraps"
        for table_id, summary in (
            ("#results-tasks", f"mean of {COPIES}"),
            ("#results-simulation", "median error"),
        ):
            table = app.screen.query_one(table_id, DataTable)
            assert table.row_count == COPIES + 1
            assert table.region.height <= 17, "tables show at most 16 rows (+ header)"
            for where in ("top", "end"):
                if where == "end":
                    table.move_cursor(row=table.row_count - 1)
                    await pilot.pause()
                lines = _visible_lines(table)
                assert summary in lines[1], f"{table_id} at the {where}: {lines[:3]}"
            assert f"task {COPIES} " in "\n".join(lines), "the last task scrolls into view"

        outcome = doctored(recorded_run.outcome)
        assert outcome.codesign is not None and outcome.codesign.design is not None
        ratio = outcome.codesign.design.gear_ratio.copy()
        ratio[2] = outcome.inputs.bounds.gear_ratio[1]  # a ratio at its bound too
        design = replace(outcome.codesign.design, gear_ratio=ratio)
        panel.show(replace(outcome, codesign=replace(outcome.codesign, design=design)))
        await pilot.pause()
        table = panel.query_one("#results-design", DataTable)
        assert "(!)" in str(table.get_row_at(0)[1]) and "(!)" in str(table.get_row_at(2)[2])
        assert table.max_scroll_x == 0, f"design table is {table.virtual_size.width} wide"
        title = str(panel.query_one("#results-design-title").render())
        assert "(from motor 0.8 kg, ratio 15;" in title


async def test_six_joint_tasks_fit_80_columns(tmp_path) -> None:
    """arm6: a task's six start angles stack on two lines, so the tasks table does not scroll
    sideways at 80x24 (it was 103 columns wide)."""
    from sessions import save_session
    from sessions.toml_io import DEFAULTS_DIR, session_from_text

    text = (DEFAULTS_DIR / "quick.toml").read_text().replace('urdf = "arm3"', 'urdf = "arm6"')
    session = tmp_path / "arm6.toml"
    save_session(session_from_text(text, "arm6"), session)
    app = CodesignApp(session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("2")
        await pilot.pause()
        tasks = app.screen.query_one("#tasks-table", DataTable)
        assert tasks.row_count == 3
        assert tasks.max_scroll_x == 0, f"tasks table is {tasks.virtual_size.width} wide"
        start = str(tasks.get_row_at(0)[2])
        assert start.count("\n") == 1 and len(start.replace("\n", ", ").split(", ")) == 6


async def test_fifty_tasks_fit_80_columns(tmp_path) -> None:
    """The bundled 50-task session: "#" and names are wider; without the Source column (the
    summary says which rows are generated) nothing is cut at 80 columns."""
    from app.widgets.tasks_panel import TasksPanel
    from sessions import default_session, save_session

    session = tmp_path / "fifty.toml"
    save_session(default_session(), session)
    app = CodesignApp(session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("2")
        await pilot.pause()
        tasks = app.screen.query_one("#tasks-table", DataTable)
        assert tasks.row_count == 50
        assert tasks.max_scroll_x == 0, f"tasks table is {tasks.virtual_size.width} wide"
        summary = str(app.screen.query_one(TasksPanel).query_one("#tasks-summary").render())
        assert summary.startswith("50 tasks: 0 listed, 50 generated (rows 1-50; seed 7")
