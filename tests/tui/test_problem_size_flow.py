"""Pilot test: the app refuses a run too large for the machine before it starts one."""

from __future__ import annotations

from pathlib import Path

from textual.message import Message
from textual.widgets import Input

from app.dialogs.error_dialog import ErrorDialog
from app.main import CodesignApp
from app.messages import RunStageChanged
from app.screens.main_screen import MainScreen
from sessions import open_store, store_path_for
from tests.tui.conftest import of_type, wait_for
from tests.tui.fake_runner import FakeRunner


async def test_a_too_large_point_count_is_refused_at_run_start(quick_session: Path) -> None:
    messages: list[Message] = []
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("3")
        screen = app.screen_stack[1]
        assert isinstance(screen, MainScreen)
        screen.query_one("#setting-points", Input).value = "400000"
        await pilot.pause()
        await pilot.press("f5")  # commits the field's text, then refuses the size
        await wait_for(pilot, lambda: isinstance(app.screen, ErrorDialog), what="error dialog")
        dialog = app.screen
        assert isinstance(dialog, ErrorDialog)
        assert dialog.title_text == "The run was not started"
        assert screen.controller.spec.transcription.points == 400_000
        assert dialog.message.startswith("problem too large: N_t=2 x N_p=400,000")
        assert "N_p (3 Settings) to at most" in dialog.hint, "the field, not the CLI flag"
        assert not screen.controller.running
        await pilot.press("enter")
        await pilot.pause()
        assert screen.query_one("#run-start").disabled is False
    assert of_type(messages, RunStageChanged) == [], "no stage may start"
    store_path = store_path_for(quick_session)
    if store_path.exists():
        with open_store(store_path) as store:
            assert store.list_runs() == []
