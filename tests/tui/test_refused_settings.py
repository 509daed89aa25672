"""A refused settings value blocks running and saving, and the message names the fields."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import Input

from app.dialogs.confirm_dialog import ConfirmDialog
from app.main import CodesignApp
from app.screens.main_screen import MainScreen
from tests.tui.fake_runner import FakeRunner


async def test_a_refused_field_blocks_run_and_save(quick_session: Path) -> None:
    runner = FakeRunner()
    before = quick_session.read_text(encoding="utf-8")
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("3")
        screen = app.screen_stack[1]
        assert isinstance(screen, MainScreen)
        screen.query_one("#setting-w_t", Input).value = "-5"
        screen.query_one("#setting-points", Input).value = "2"
        await pilot.pause()
        assert screen.controller.dirty is False  # neither value reached the session
        shown: list[str] = []
        app.notify = lambda message, **kwargs: shown.append(str(message))  # type: ignore[method-assign]
        await pilot.press("f5")
        await pilot.pause()
        assert runner.runs == [], "a run with refused settings must not start"
        assert shown and shown[-1].startswith("Not started: Settings refused")
        assert "w_t" in shown[-1] and "N_p" in shown[-1]
        screen.controller.dirty = True  # as after any other edit
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert shown[-1].startswith("Not saved: Settings refused")
        assert quick_session.read_text(encoding="utf-8") == before
        screen.query_one("#setting-w_t", Input).value = "20"
        screen.query_one("#setting-points", Input).value = "12"
        await pilot.pause()
        await pilot.press("f5")
        await pilot.pause()
        assert len(runner.runs) == 1 and runner.runs[0].weights.w_t == 20.0


async def test_quit_and_open_ask_before_dropping_unsaved_changes(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        screen = app.screen_stack[1]
        assert isinstance(screen, MainScreen)
        await pilot.press("2", "c")  # duplicate a task: the session is modified
        assert screen.controller.dirty
        await pilot.press("ctrl+q")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmDialog), "quitting with unsaved changes asks"
        await pilot.press("n")
        await pilot.pause()
        assert app.is_running and app.screen is screen and screen.controller.dirty
        other = quick_session.with_name("other.toml")
        other.write_text(quick_session.read_text(encoding="utf-8"), encoding="utf-8")
        screen.open_path(other)
        await pilot.pause()
        assert isinstance(app.screen, ConfirmDialog), "opening another session asks"
        await pilot.press("escape")
        await pilot.pause()
        assert screen.controller.path == quick_session and screen.controller.dirty
        await pilot.press("ctrl+q")
        await pilot.pause()
        assert app.return_code is None, "still open until answered"
        await pilot.press("y")
        await pilot.pause()
        assert app.return_code == 0, "y quits"
