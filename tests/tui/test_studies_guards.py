"""Studies guard the user's work: a cancel drops the point in progress at once, values typed for
one kind stay with it, Enter in the values field runs, and a bad value is refused up front (in
the app's words) without wiping the points shown."""

from __future__ import annotations

import time
from pathlib import Path

from textual.message import Message
from textual.widgets import DataTable, Input, Select, Static

from app.dialogs.error_dialog import ErrorDialog
from app.main import CodesignApp
from app.messages import StudyFinished, StudyPointFinished
from app.widgets.study_plot import StudyPlot
from sessions import RunStatus, open_store, store_path_for
from sessions.runs.studies import StudyKind
from tests.tui.conftest import of_type, wait_for, write_session
from tests.tui.fake_runner import FakeRunner

CANCEL_WITHIN_S = 2.0
"""Was the rest of the point (tens of seconds at 40 tasks); measured 0.15-0.6 s, more under load."""


async def test_cancel_drops_the_point_in_progress_and_keeps_the_rest(tmp_path: Path) -> None:
    """N_t 1 then 40 (35 points): the second point builds and solves for many seconds."""
    session = write_session(tmp_path, "study", tasks=1, points=35)
    messages: list[Message] = []
    app = CodesignApp(session)
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("8")
        screen = app.screen
        screen.query_one("#studies-kind", Select).value = StudyKind.N_T.value
        await pilot.pause()
        screen.query_one("#studies-values", Input).value = "1, 40"
        await pilot.press("r")
        await wait_for(
            pilot, lambda: bool(of_type(messages, StudyPointFinished)), timeout=120, what="point"
        )
        await pilot.pause(0.5)  # inside the second point
        pressed = time.monotonic()
        await pilot.press("c")
        await wait_for(pilot, lambda: bool(of_type(messages, StudyFinished)), what="the end")
        took = time.monotonic() - pressed
        result = of_type(messages, StudyFinished)[-1].result
        assert took < CANCEL_WITHIN_S, f"cancel took {took:.2f} s"
        print(f"\nstudy cancel: {1e3 * took:.0f} ms")
        assert [p.value for p in result.points] == [1.0], "the finished point stays"
        assert screen.query_one("#studies-table", DataTable).row_count == 1
        design = screen.query_one("#studies-plot-design", StudyPlot)
        drawn = str(design.render())
        assert "motor mass, kg" in drawn and "gear ratio" in drawn, "one panel each"
        legend = str(screen.query_one("#studies-plot-design-legend", Static).render())
        assert all(name in legend for name in result.joint_names), "joints named in the legend"
        assert not any(name in drawn for name in result.joint_names), "legend outside the data"
        with open_store(store_path_for(session)) as store:
            run = store.list_runs()[-1]
            assert run.status is RunStatus.CANCELLED
            assert len(store.load_run(run.run_id, arrays=False).stages) == 1

        # A bad value for another kind is refused before anything starts, in the app's words.
        screen.query_one("#studies-kind", Select).value = StudyKind.N_P.value
        await pilot.pause()
        field = screen.query_one("#studies-values", Input)
        assert field.value == "", "N_t's values do not carry over to N_p"
        field.value = "1, 100"
        field.focus()
        await pilot.press("enter")
        await wait_for(pilot, lambda: isinstance(app.screen, ErrorDialog), what="error dialog")
        assert "N_p = 1: N_p must be an integer >= 3" in app.screen.message
        assert "--points" not in app.screen.message + app.screen.hint
        await pilot.press("escape")
        assert screen.query_one("#studies-table", DataTable).row_count == 1, "results kept"
        screen.query_one("#studies-kind", Select).value = StudyKind.N_T.value
        await pilot.pause()
        assert field.value == "1, 40", "each kind keeps its own values"


async def test_enter_in_the_values_field_runs_the_study(quick_session: Path) -> None:
    runner = FakeRunner()
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("8")
        await pilot.pause()
        field = app.screen.query_one("#studies-values", Input)
        field.focus()
        await pilot.pause()
        await pilot.press("0", ".", "5")
        assert field.value == "0.5"
        await pilot.press("enter")
        await app.workers.wait_for_complete()
        await pilot.pause()
        assert [kind for _, kind in runner.studies] == [StudyKind.W_T]
        assert app.screen.query_one("#tabs").active == "studies", "digits typed, no tab switch"
