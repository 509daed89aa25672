"""Pilot tests with real solves: a tiny w_t study in the Studies tab (solved in a child process,
like runs, its points on that process's workers), its store and its CSV."""

from __future__ import annotations

import asyncio
import multiprocessing
from pathlib import Path

import pytest
from textual.message import Message
from textual.widgets import DataTable, Input, TabbedContent

from app.dialogs.error_dialog import ErrorDialog
from app.main import CodesignApp
from app.messages import StudyFinished, StudyPointFinished
from app.run_worker import PointRelay
from app.screens.main_screen import MainScreen
from app.widgets.studies_panel import StudiesPanel, parse_values
from sessions.errors import SessionError
from sessions.runs.process_tree import descendants
from sessions.runs.studies import StudyKind
from tests.tui.conftest import of_type, wait_for, write_session


def main_screen(app: CodesignApp) -> MainScreen:
    screen = app.screen_stack[1]
    assert isinstance(screen, MainScreen)
    return screen


def study_workers() -> set[int]:
    """The pool workers below this process's children (the study's process): spawned
    multiprocessing children, not the C compiler it may run."""
    found = set()
    for child in multiprocessing.active_children():
        for pid in descendants(child.pid) if child.pid is not None else ():
            try:
                command = Path(f"/proc/{pid}/cmdline").read_bytes()
            except OSError:
                continue  # ended meanwhile
            if b"multiprocessing" in command:
                found.add(pid)
    return found


async def test_wt_study_streams_points_on_two_workers_plots_and_exports_csv(
    tmp_path: Path,
) -> None:
    """One app and one real study for all of it (each cost an app start and a study process):
    a bad value is refused in the error dialog first, then the study streams its points from
    two worker processes, in point order, exports them as CSV, and a rerun solves nothing."""
    session = write_session(tmp_path, "study", tasks=2)
    messages: list[Message] = []
    app = CodesignApp(session)
    seen: set[int] = set()

    def finished() -> bool:
        seen.update(study_workers())
        return bool(of_type(messages, StudyFinished))

    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("8")
        screen = main_screen(app)
        assert screen.query_one(TabbedContent).active == "studies"
        panel = screen.query_one(StudiesPanel)
        screen.query_one("#studies-values", Input).value = "1, ten"
        await pilot.click("#studies-run")
        await wait_for(pilot, lambda: isinstance(app.screen, ErrorDialog), what="error dialog")
        assert "ten" in app.screen.message
        assert not screen.controller.studying
        await pilot.press("escape")
        await wait_for(pilot, lambda: app.screen is screen, what="the dialog to close")

        screen.query_one("#studies-values", Input).value = "1, 10, 100"
        await pilot.click("#studies-run")
        await wait_for(pilot, finished, what="study", timeout=120.0)
        await app.workers.wait_for_complete()
        await pilot.pause()
        assert len(seen) == 2, f"worker processes seen: {sorted(seen)}"
        # the hook sees a message at every pump it reaches: keep one of each
        points = list({id(m): m for m in of_type(messages, StudyPointFinished)}.values())
        assert [(m.done, m.total) for m in points] == [(1, 3), (2, 3), (3, 3)]
        result = of_type(messages, StudyFinished)[-1].result
        assert result.kind is StudyKind.W_T
        assert [p.value for p in result.points] == [1.0, 10.0, 100.0], "in point order"
        assert all(p.status == "converged" for p in result.points)
        assert result.run_id is not None, "a saved session streams the points into its store"
        assert screen.query_one("#studies-table", DataTable).row_count == 3
        assert panel.query_one("#studies-export").disabled is False
        assert "3 points" in str(panel.query_one("#studies-progress").render())
        csv_path = tmp_path / "out" / "study.csv"
        csv_path.parent.mkdir()
        panel.export_to(csv_path)
        lines = csv_path.read_text().splitlines()
        assert lines[0].startswith("value,status,iterations,motor_mass_kg_")
        assert len(lines) == 4 and lines[1].startswith("1,") and lines[3].startswith("100,")

        # Points and result relayed in one burst from a thread while the panel is busy: the
        # result is handled after every point (CI once saw 5 rows for 3 points).
        job = of_type(messages, StudyFinished)[-1].job
        relay = PointRelay(panel, screen)

        def burst() -> None:
            for m in points:
                relay(m.done, m.total, m.point)
            relay.finished(result, job)

        async def busy() -> None:  # the panel's queue waits, as on a loaded machine
            await asyncio.sleep(0.3)

        mark = len(messages)
        panel.call_later(busy)
        await asyncio.to_thread(burst)
        await wait_for(
            pilot, lambda: bool(of_type(messages[mark:], StudyFinished)), what="the replay"
        )
        await pilot.pause()
        assert screen.query_one("#studies-table", DataTable).row_count == 3

        # A rerun of the same study finds every point in the store and solves nothing.
        mark = len(messages)
        await pilot.press("r")
        await wait_for(
            pilot,
            lambda: bool(of_type(messages[mark:], StudyFinished)),
            what="rerun",
            timeout=120.0,
        )
        rerun = of_type(messages[mark:], StudyFinished)[-1].result
        assert [p.reused for p in rerun.points] == [True, True, True]
        assert not of_type(messages[mark:], StudyPointFinished)
        assert screen.query_one("#studies-table", DataTable).row_count == 3


def test_parse_values() -> None:
    assert parse_values(StudyKind.W_T, "") is None
    assert parse_values(StudyKind.W_T, " 1, 1e2 ,") == (1.0, 100.0)
    assert parse_values(StudyKind.SINGLE, "3") is None
    with pytest.raises(SessionError):
        parse_values(StudyKind.N_T, "2.5")
    with pytest.raises(SessionError):
        parse_values(StudyKind.W_T, "-1")
