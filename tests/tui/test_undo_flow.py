"""Pilot tests of undo and redo: ctrl+z, ctrl+y and ctrl+shift+z over task and settings edits."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import DataTable, Input

from app.main import CodesignApp
from app.screens.main_screen import MainScreen
from tests.tui.fake_runner import FakeRunner


def main_screen(app: CodesignApp) -> MainScreen:
    screen = app.screen_stack[1]
    assert isinstance(screen, MainScreen)
    return screen


async def test_undo_and_redo_a_deleted_task(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        screen = main_screen(app)
        table = screen.query_one("#tasks-table", DataTable)
        await pilot.press("2")
        rows = table.row_count
        await pilot.press("d")
        await pilot.press("y")
        await pilot.pause()
        assert screen.controller.spec.tasks.count == 1 and table.row_count == rows - 1
        assert screen.title.endswith(" *")
        await pilot.press("ctrl+z")
        assert screen.controller.spec.tasks.count == 2 and table.row_count == rows
        assert not screen.title.endswith(" *"), "undone back to the saved session"
        await pilot.press("ctrl+y")
        assert screen.controller.spec.tasks.count == 1
        await pilot.press("ctrl+z", "ctrl+shift+z")
        assert screen.controller.spec.tasks.count == 1
        await pilot.press("ctrl+y")
        assert any("Nothing to redo" in n.message for n in app.notification_log)


async def test_undo_a_settings_edit_puts_the_form_back(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        screen = main_screen(app)
        await pilot.press("3")
        await pilot.click("#setting-points")
        await pilot.press("end", "backspace", "backspace", "2", "5")  # 12 -> 25
        await pilot.pause()
        assert screen.controller.spec.transcription.points == 12, "held until left"
        await pilot.press("enter")
        await pilot.pause()
        assert screen.controller.spec.transcription.points == 25
        await pilot.press("ctrl+z")  # works from inside the field
        await pilot.pause()
        assert screen.controller.spec.transcription.points == 12
        assert screen.query_one("#setting-points", Input).value == "12"
        await pilot.press("ctrl+y")
        await pilot.pause()
        assert screen.query_one("#setting-points", Input).value == "25"


async def test_the_focused_field_stands_out_and_keeps_its_digits(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        screen = main_screen(app)
        await pilot.press("3")
        points = screen.query_one("#setting-points", Input)
        w_t = screen.query_one("#setting-w_t", Input)
        points.focus()
        await pilot.pause()
        assert points.styles.background != w_t.styles.background, "focus is marked"
        label = points.parent.query_one(".field-label")
        assert label.styles.text_style.bold, "and so is the field's label"
        await pilot.press("end", "4")  # 12 -> 124: a digit types, it does not switch tabs
        assert screen.query_one("#tabs").active == "settings"
        assert points.value == "124"
        await pilot.press("escape", "4")
        assert screen.query_one("#tabs").active == "run", "out of the field digits switch"
