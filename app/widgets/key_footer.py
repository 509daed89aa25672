"""The footer with the keys that matter everywhere first, so a narrow terminal still shows them."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.widgets import Footer
from textual.widgets._footer import FooterKey  # not exported by textual.widgets (8.2.8, pinned)

FIRST_KEYS = ("f5", "f6", "ctrl+s", "f1")
"""Run, cancel, save and help: shown before the keys of the view in focus."""


def _place(widget: object) -> int:
    """Sort key: the keys in FIRST_KEYS in that order, then the others as Textual lists them
    (the focused view's keys first), the command palette last (Textual docks it right)."""
    if isinstance(widget, FooterKey):
        if widget.has_class("-command-palette"):
            return len(FIRST_KEYS) + 1
        if widget.key in FIRST_KEYS:
            return FIRST_KEYS.index(widget.key)
    return len(FIRST_KEYS)


class KeyFooter(Footer):
    """Textual's footer lists the focused widget's keys first; at 80 columns the view's keys
    (five on the Tasks tab) pushed Run (F5) out of sight. This one lists F5, F6, ^s and F1 first
    and uses the compact style."""

    DEFAULT_CSS = """
    KeyFooter.-compact FooterKey.-command-palette {
        margin-right: 0;  /* the compact footer's margin left the last column unpainted: the */
        padding-right: 1;  /* key scrolled under the palette showed a letter there (^p paletteo) */
    }
    """

    def __init__(self, **kwargs: object) -> None:
        super().__init__(compact=True, **kwargs)  # type: ignore[arg-type]

    def compose(self) -> ComposeResult:
        yield from sorted(super().compose(), key=_place)
