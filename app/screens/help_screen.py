"""The help screen: what the designer does and every key, read from the bindings themselves."""

from __future__ import annotations

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import VerticalScroll
from textual.keys import format_key
from textual.screen import ModalScreen
from textual.widgets import Markdown

INTRO = """\
# codesign-tui

Co-optimise each joint's **motor mass and gear ratio** with the motions of all tasks, then
pick real maxon parts. Work left to right through the tabs: check the **robot**, edit the
**tasks**, set the **weights**, **run** (live solver log), read the **results** (torque-speed
plots inside the motor's envelope), step through the **selection**, reopen past runs in **history**,
sweep w_t, N_t or N_p in **studies** (plots, CSV export).

Ctrl+P opens the command palette (every action below). Mouse clicks work everywhere.
"""


def _key_text(binding: Binding) -> str:
    """The keys as a user types them ("?" for question_mark, "]" for right_square_bracket)."""
    return " / ".join(binding.key_display or format_key(key) for key in binding.key.split(","))


def help_markdown(view: str | None = None) -> str:
    """The help text, with one table row per binding; the keys of `view` (a tab) first."""
    from app.commands import action_catalogue  # deferred: commands imports the main screen

    header = ["| Where | Key | Action |", "|---|---|---|"]
    rows, own = list(header), ["| Key | Action |", "|---|---|"]
    for tab, binding in action_catalogue():
        rows.append(f"| {tab or 'anywhere'} | `{_key_text(binding)}` | {binding.tooltip} |")
        if view is not None and tab == view:
            own.append(f"| `{_key_text(binding)}` | {binding.tooltip} |")
    rows.append("| anywhere | `ctrl+p` | Command palette |")
    rows.append("| anywhere | `ctrl+q` | Quit |")
    rows.append("| dialogs | `escape` | Close without changes |")
    first = (
        f"# Keys of the {view.title()} view\n\n" + "\n".join(own) + "\n\n"
        if view is not None and len(own) > 2
        else ""
    )
    return first + INTRO + "\n## All keys\n\n" + "\n".join(rows) + "\n"


class HelpScreen(ModalScreen[None]):
    """Lists the keys; Escape, q or F1 closes it."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding(
            "escape,q,f1,question_mark", "close", "Close", id="help.close", tooltip="Close the help"
        ),
    ]

    def __init__(self, view: str | None = None) -> None:
        super().__init__()
        self.view = view
        """The tab whose keys come first (None: the general help only)."""

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="help-body"):
            yield Markdown(help_markdown(self.view))

    def action_close(self) -> None:
        """Close the help."""
        self.dismiss(None)
