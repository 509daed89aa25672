"""Ask for a file path: an Input with completion above a DirectoryTree picker."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Button, DirectoryTree, Input, Label, Static

from app.widgets.path_suggester import PathSuggester


class FilteredTree(DirectoryTree):
    """A DirectoryTree showing folders and files with the given suffixes (hidden ones left out)."""

    def __init__(self, path: Path, suffixes: tuple[str, ...], **kwargs: object) -> None:
        self.suffixes = suffixes
        super().__init__(path, **kwargs)  # type: ignore[arg-type]

    def filter_paths(self, paths: Iterable[Path]) -> Iterable[Path]:
        """Folders and matching files only."""
        return [
            path
            for path in paths
            if not path.name.startswith(".")
            and (path.is_dir() or not self.suffixes or path.suffix in self.suffixes)
        ]


class PathInput(Input):
    """An Input where Tab takes the completion on offer (and moves on when there is none)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding(
            "tab",
            "complete",
            "Complete",
            show=False,
            id="path.complete",
            tooltip="Take the suggested completion of the path",
        ),
    ]

    def action_complete(self) -> None:
        """Accept the suggestion, or move the focus on."""
        suggestion = self._suggestion
        if suggestion and suggestion != self.value:
            self.value = suggestion
            self.cursor_position = len(suggestion)
        else:
            self.screen.focus_next()


class PathDialog(ModalScreen[Path | None]):
    """Returns the chosen path, or None when cancelled.

    Args:
        title: What the path is for ("Open session or URDF", "Save session as").
        suffixes: File suffixes to offer, e.g. (".toml", ".urdf").
        start: Folder the picker starts in, and the Input's initial text.
        must_exist: Refuse a path that is not an existing file (open), else allow new (save).
    """

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "cancel", "Cancel", id="path.cancel", tooltip="Close without a path"),
    ]

    def __init__(
        self, title: str, suffixes: tuple[str, ...], start: Path, *, must_exist: bool
    ) -> None:
        super().__init__(classes="dialog-screen")
        self.title_text, self.suffixes, self.must_exist = title, suffixes, must_exist
        self.start = start if start.is_dir() else start.parent
        self.initial = str(start) + ("/" if start.is_dir() else "")

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog path-dialog"):
            yield Label(self.title_text, classes="dialog-title")
            yield PathInput(
                self.initial,
                placeholder="path (Tab completes)",
                suggester=PathSuggester(self.suffixes),
                id="path-input",
            )
            yield Static("", id="path-error", classes="field-error")
            yield FilteredTree(self.start, self.suffixes, id="path-tree")
            with Horizontal(classes="dialog-buttons"):
                yield Button("OK", variant="primary", id="path-ok")
                yield Button("Cancel", id="path-cancel")

    def on_mount(self) -> None:
        self.query_one("#path-input", Input).focus()

    @on(DirectoryTree.FileSelected)
    def _file_picked(self, event: DirectoryTree.FileSelected) -> None:
        event.stop()
        self.query_one("#path-input", Input).value = str(event.path)
        self._accept()

    @on(DirectoryTree.DirectorySelected)
    def _folder_picked(self, event: DirectoryTree.DirectorySelected) -> None:
        event.stop()
        self.query_one("#path-input", Input).value = f"{event.path}/"

    @on(Input.Submitted, "#path-input")
    @on(Button.Pressed, "#path-ok")
    def _accept(self) -> None:
        text = self.query_one("#path-input", Input).value.strip()
        path = Path(text).expanduser() if text else None
        problem = self._problem(path)
        if problem:
            self.query_one("#path-error", Static).update(f"Path: {problem}")
            return
        self.dismiss(path)

    def _problem(self, path: Path | None) -> str:
        if path is None:
            return "Type a path or pick a file below."
        if path.is_dir():
            return "That is a folder: pick a file in it."
        if self.must_exist and not path.is_file():
            return f"No such file: {path}"
        if self.suffixes and path.suffix not in self.suffixes:
            return f"Expected a {' or '.join(self.suffixes)} file."
        if not self.must_exist and not path.parent.is_dir():
            return f"Folder does not exist: {path.parent}"
        return ""

    @on(Button.Pressed, "#path-cancel")
    def action_cancel(self) -> None:
        """Close without choosing."""
        self.dismiss(None)
