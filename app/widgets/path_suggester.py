"""Completion of file-system paths in an Input (Tab or Right accepts the suggestion)."""

from __future__ import annotations

from pathlib import Path

from textual.suggester import Suggester


class PathSuggester(Suggester):
    """Suggests the first existing entry that completes the typed path."""

    def __init__(self, suffixes: tuple[str, ...] = ()) -> None:
        super().__init__(use_cache=False, case_sensitive=True)
        self.suffixes = suffixes

    async def get_suggestion(self, value: str) -> str | None:
        """The first directory or matching file whose path starts with `value`."""
        if not value:
            return None
        typed = Path(value).expanduser()
        folder, stem = (typed, "") if value.endswith("/") else (typed.parent, typed.name)
        try:
            entries = sorted(folder.iterdir())
        except OSError:
            return None
        for entry in entries:
            if entry.name.startswith(".") and not stem.startswith("."):
                continue
            if not entry.name.startswith(stem) or entry.name == stem:
                continue
            if entry.is_dir() or not self.suffixes or entry.suffix in self.suffixes:
                prefix = value[: len(value) - len(stem)]
                return prefix + entry.name + ("/" if entry.is_dir() else "")
        return None
