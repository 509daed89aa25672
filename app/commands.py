"""The command palette: every action of the designer, found by its description."""

from __future__ import annotations

from collections.abc import Iterator
from functools import partial

from textual.binding import Binding
from textual.command import DiscoveryHit, Hit, Hits, Provider

from app.screens.main_screen import PANELS, MainScreen


def action_catalogue() -> Iterator[tuple[str | None, Binding]]:
    """(tab or None for the whole screen, binding) for every action of the designer."""
    for binding in MainScreen.BINDINGS:
        if isinstance(binding, Binding):
            yield None, binding
    for tab, panel in PANELS.items():
        for binding in panel.BINDINGS:
            if isinstance(binding, Binding):
                yield tab, binding


def _title(tab: str | None, binding: Binding) -> str:
    key = binding.key_display or binding.key.split(",")[0]
    where = f"{tab.title()}: " if tab else ""
    return f"{where}{binding.description}  ({key})"


class DesignerCommands(Provider):
    """Offers every binding of the main screen and of its panels."""

    def _commands(self) -> Iterator[tuple[str, str, object]]:
        screen = self.screen if isinstance(self.screen, MainScreen) else None
        if screen is None:
            return
        for tab, binding in action_catalogue():
            if tab is None:
                run = partial(screen.run_action, binding.action)
            else:
                run = partial(screen.run_panel_action, tab, binding.action)
            yield _title(tab, binding), binding.tooltip, run

    async def discover(self) -> Hits:
        """List every action when the palette opens."""
        for title, help_text, run in self._commands():
            yield DiscoveryHit(title, run, help=help_text)  # type: ignore[arg-type]

    async def search(self, query: str) -> Hits:
        """Actions whose title matches what was typed."""
        matcher = self.matcher(query)
        for title, help_text, run in self._commands():
            score = matcher.match(title)
            if score > 0:
                yield Hit(score, matcher.highlight(title), run, help=help_text)  # type: ignore[arg-type]
