"""Quitting while a run or a study goes on asks first (as opening another session does); `n`
keeps it going, `y` cancels it and quits (fake runner that holds until cancelled)."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import Label, Static

from app.dialogs.confirm_dialog import ConfirmDialog
from app.main import CodesignApp
from app.screens.main_screen import MainScreen
from tests.tui.conftest import wait_for
from tests.tui.fake_runner import FakeRunner


def _main(app: CodesignApp) -> MainScreen:
    screen = app.screen_stack[1]
    assert isinstance(screen, MainScreen)
    return screen


async def _ask_to_quit(app: CodesignApp, pilot) -> str:
    """Press ctrl+q; the question the app asks ("" when it quits without asking)."""
    await pilot.press("ctrl+q")
    await pilot.pause()
    if not isinstance(app.screen, ConfirmDialog):
        return ""
    return str(app.screen.query_one("#confirm-message", Static).render())


async def test_quit_during_a_run_asks_and_n_keeps_it_running(quick_session: Path) -> None:
    runner = FakeRunner(hold=True)
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, runner.started.is_set, what="the run to start")
        question = await _ask_to_quit(app, pilot)
        assert question == "Quit this session and cancel its run going on?"
        await pilot.press("n")
        await pilot.pause()
        screen = _main(app)
        assert app.return_code is None and app.screen is screen
        assert screen.controller.running, "n keeps the run going"
        await pilot.press("2", "c")  # unsaved changes too: both are named
        question = await _ask_to_quit(app, pilot)
        assert question == (
            "Quit this session and cancel its run going on and drop its unsaved changes?"
        )
        await pilot.press("y")
        await pilot.pause()
        assert app.return_code == 0, "y quits"


async def test_quit_during_a_study_asks(quick_session: Path) -> None:
    runner = FakeRunner(hold=True)
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("8")
        await pilot.click("#studies-run")
        await wait_for(pilot, runner.started.is_set, what="the study to start")
        question = await _ask_to_quit(app, pilot)
        assert question == "Quit this session and cancel its study going on?"
        await pilot.press("y")
        await pilot.pause()
        assert app.return_code == 0


async def test_quit_with_nothing_going_on_does_not_ask(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        assert await _ask_to_quit(app, pilot) == ""
        assert app.return_code == 0


async def test_a_run_ending_while_the_quit_question_is_open_rewords_it(
    quick_session: Path,
) -> None:
    """The question asked during a run must not still offer to cancel it once it has ended."""
    runner = FakeRunner(hold=True)
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, runner.started.is_set, what="the run to start")
        assert await _ask_to_quit(app, pilot) == "Quit this session and cancel its run going on?"
        runner.hold = False  # the run finishes behind the question
        await wait_for(pilot, lambda: not _main(app).controller.running, what="the run's end")
        await pilot.pause()
        dialog = app.screen
        assert isinstance(dialog, ConfirmDialog), "the question stays open"
        message = str(dialog.query_one("#confirm-message", Static).render())
        assert message == "The run ended meanwhile. Quit this session?"
        assert str(dialog.query_one("#confirm-title", Label).render()) == "Nothing going on now"
        await pilot.press("y")
        await pilot.pause()
        assert app.return_code == 0


async def test_a_run_ending_while_the_open_question_is_open_rewords_it(
    quick_session: Path,
) -> None:
    runner = FakeRunner(hold=True)
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, runner.started.is_set, what="the run to start")
        await pilot.press("2", "c")  # an unsaved change stays in the question
        _main(app).open_path(quick_session)
        await pilot.pause()
        runner.hold = False
        await wait_for(pilot, lambda: not _main(app).controller.running, what="the run's end")
        await pilot.pause()
        message = str(app.screen.query_one("#confirm-message", Static).render())
        assert message == (
            "The run ended meanwhile. Open quick.toml, leave this session and drop its unsaved"
            " changes?"
        )
