"""The dialogs fit 80x24: the task dialog's error line and buttons show and take the focus."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import Button, Input, Static

from app.dialogs.generate_dialog import GenerateDialog
from app.dialogs.task_dialog import TaskDialog
from app.main import CodesignApp
from tests.tui.conftest import wait_for
from tests.tui.fake_runner import FakeRunner
from tests.tui.layout_checks import fully_visible


async def test_task_dialog_shows_an_unreachable_target_and_its_buttons_at_80x24(
    quick_session: Path,
) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("2", "a")
        await wait_for(pilot, lambda: isinstance(app.screen, TaskDialog), what="the task dialog")
        dialog = app.screen
        assert isinstance(dialog, TaskDialog)
        dialog.query_one("#task-target", Input).value = "2, 2, 2"
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is dialog, "an unreachable target must not close the dialog"
        error = dialog.query_one("#task-error", Static)
        assert "out of reach" in str(error.render())
        assert fully_visible(dialog, error), f"error line at {error.region}, off screen"
        for button in dialog.query(Button):
            assert fully_visible(dialog, button), f"{button.id} at {button.region}"
        while not isinstance(dialog.focused, Button):
            await pilot.press("tab")
        await pilot.pause()
        assert fully_visible(dialog, dialog.focused), "Tab lands on a button off screen"


async def test_generate_dialog_fits_80x24(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("2", "g")
        await wait_for(pilot, lambda: isinstance(app.screen, GenerateDialog), what="the dialog")
        dialog = app.screen
        assert isinstance(dialog, GenerateDialog)
        dialog.query_one("#generate-count", Input).value = "0"
        await pilot.press("enter")
        await pilot.pause()
        error = dialog.query_one("#generate-error", Static)
        assert str(error.render()), "a count of 0 is refused with a message"
        for widget in (error, *dialog.query(Button)):
            assert fully_visible(dialog, widget), f"{widget.id} at {widget.region}"
