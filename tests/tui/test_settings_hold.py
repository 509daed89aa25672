"""Pilot tests: a settings field holds its text until it is left valid, every refused field
blocks Run and Save and is named, and undo leaves no text field focused."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import Input, Static

from app.main import CodesignApp
from app.screens.main_screen import MainScreen
from tests.tui.fake_runner import FakeRunner


def main_screen(app: CodesignApp) -> MainScreen:
    screen = app.screen_stack[1]
    assert isinstance(screen, MainScreen)
    return screen


async def test_a_field_commits_only_the_text_it_is_left_with(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        screen = main_screen(app)
        await pilot.press("3")
        await pilot.click("#setting-ratio_min")
        await pilot.press("end", "backspace", "2")  # "1" -> "2": valid, but still typing
        await pilot.pause()
        assert screen.controller.spec.design.gear_ratio_bounds[0] == 1.0, "2 is not committed"
        await pilot.press("3")  # "23" > the initial ratio 15: refused
        await pilot.pause()
        assert screen.controller.spec.design.gear_ratio_bounds[0] == 1.0
        assert not screen.controller.dirty, "no '*': nothing reached the session"
        assert "Gear ratio min" in str(screen.query_one("#settings-error", Static).render())
        await pilot.press("backspace", "enter")  # "2", left with Enter: committed
        await pilot.pause()
        assert screen.controller.spec.design.gear_ratio_bounds[0] == 2.0
        await pilot.press("3", "tab")  # "23" again, left with Tab: refused, still shown
        await pilot.pause()
        assert screen.controller.spec.design.gear_ratio_bounds[0] == 2.0
        assert screen.query_one("#setting-ratio_min", Input).value == "23"


async def test_every_refused_field_blocks_run_and_save_and_is_named(
    quick_session: Path,
) -> None:
    runner = FakeRunner()
    before = quick_session.read_text(encoding="utf-8")
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(120, 40)) as pilot:
        screen = main_screen(app)
        await pilot.press("3")
        await pilot.click("#setting-ratio_min")
        await pilot.press("end", "backspace", "2", "3")  # refused (initial ratio 15)
        await pilot.click("#setting-points")
        await pilot.press("end", "backspace", "backspace", "0", "full_stop", "1")  # refused
        await pilot.click("#setting-w_t")
        await pilot.press("end", "backspace", "backspace", "2", "0", "enter")  # valid
        await pilot.pause()
        assert screen.controller.spec.weights.w_t == 20.0, "a valid field still commits"
        error = str(screen.query_one("#settings-error", Static).render())
        assert "Gear ratio min" in error and "N_p" in error, "another edit keeps the refusals"
        shown: list[str] = []
        app.notify = lambda message, **kwargs: shown.append(str(message))  # type: ignore[method-assign]
        await pilot.press("f5")
        await pilot.pause()
        assert runner.runs == [], "a run with refused settings must not start"
        assert shown[-1].startswith("Not started: Settings refused")
        assert "Gear ratio min" in shown[-1] and "N_p" in shown[-1]
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert shown[-1].startswith("Not saved: Settings refused")
        assert "Gear ratio min" in shown[-1] and "N_p" in shown[-1]
        assert quick_session.read_text(encoding="utf-8") == before


async def test_undo_leaves_no_text_field_focused(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        screen = main_screen(app)
        await pilot.press("3")
        await pilot.click("#setting-ratio_min")
        await pilot.press("end", "backspace", "2", "enter")
        await pilot.pause()
        assert screen.controller.spec.design.gear_ratio_bounds[0] == 2.0
        await pilot.press("ctrl+z")
        await pilot.pause()
        assert screen.controller.spec.design.gear_ratio_bounds[0] == 1.0
        assert not isinstance(screen.focused, Input), "undo leaves the field"
        await pilot.press("4")  # switches views, types nothing
        await pilot.pause()
        assert screen.query_one("#tabs").active == "run"
        assert screen.query_one("#setting-ratio_min", Input).value == "1"
        await pilot.press("3", "ctrl+y")  # redo from outside a field
        await pilot.pause()
        assert screen.controller.spec.design.gear_ratio_bounds[0] == 2.0
        await pilot.click("#setting-w_t")
        await pilot.press("escape", "ctrl+z")  # undo after leaving another field
        await pilot.pause()
        assert screen.controller.spec.design.gear_ratio_bounds[0] == 1.0
        assert not isinstance(screen.focused, Input)
        await pilot.press("4")
        assert screen.query_one("#tabs").active == "run"
