"""Keyboard details: Escape leaves a text field; the help names keys as they are typed."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import Input, TabbedContent

from app.main import CodesignApp
from app.screens.help_screen import help_markdown
from app.screens.main_screen import MainScreen
from tests.tui.fake_runner import FakeRunner


def test_help_shows_keys_as_typed() -> None:
    text = help_markdown()
    assert "`f1 / ?`" in text
    for raw in ("question_mark", "right_square_bracket", "left_square_bracket"):
        assert raw not in text


async def test_escape_leaves_a_field_so_digits_switch_views_and_the_tab_keeps_the_focus(
    quick_session: Path,
) -> None:
    """A digit typed right after Escape switches views, not typing into the field; and after
    Escape the tab's own keys work at once: the focus lands on its main content (the settings
    form, the studies controls), not on nothing. One app for both (an app start each)."""
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        screen = app.screen_stack[1]
        assert isinstance(screen, MainScreen)
        await pilot.press("3")
        field = screen.query_one("#setting-points", Input)
        field.focus()
        await pilot.pause()
        before = field.value
        await pilot.press("escape", "2")
        await pilot.pause()
        assert field.value == before, "the digit must not type into the field"
        assert screen.query_one("#tabs", TabbedContent).active == "tasks"

        await pilot.press("3")
        screen.query_one("#setting-points", Input).focus()
        await pilot.press("escape")
        await pilot.pause()
        assert app.focused is screen.query_one("#settings-panel")
        await pilot.press("8")
        screen.query_one("#studies-values", Input).focus()
        await pilot.press("escape")
        await pilot.pause()
        assert app.focused is screen.query_one("#studies-kind")
