"""The theme a user picks is the theme of the next start; a broken preferences file is ignored."""

from __future__ import annotations

from pathlib import Path

from app.main import CodesignApp
from app.preferences import DEFAULT_THEME, preferences_path
from tests.tui.fake_runner import FakeRunner


async def _theme_at_start(session: Path, choose: str | None = None) -> str:
    app = CodesignApp(session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        started = app.theme
        if choose is not None:
            app.theme = choose
            await pilot.pause()
    return started


async def test_the_chosen_theme_comes_back(quick_session: Path) -> None:
    assert await _theme_at_start(quick_session, choose="nord") == DEFAULT_THEME
    assert 'theme = "nord"' in preferences_path().read_text(encoding="utf-8")
    assert await _theme_at_start(quick_session) == "nord"


async def test_a_broken_preferences_file_gives_the_default(quick_session: Path) -> None:
    preferences_path().parent.mkdir(parents=True, exist_ok=True)
    preferences_path().write_text("theme = [unclosed", encoding="utf-8")
    assert await _theme_at_start(quick_session) == DEFAULT_THEME
    preferences_path().write_text('theme = "no-such-theme"', encoding="utf-8")
    assert await _theme_at_start(quick_session) == DEFAULT_THEME
