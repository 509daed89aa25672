"""The user's app preferences (today: the theme), kept across starts.

Stored as TOML in `$XDG_CONFIG_HOME/codesign-tui/preferences.toml` (default `~/.config`). An
unreadable file is ignored (the defaults apply) rather than stopping the app from starting.
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path

import tomli_w

from codesign.files import write_text_atomically

DEFAULT_THEME = "textual-dark"


def preferences_path() -> Path:
    """Where the preferences live."""
    base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / "codesign-tui" / "preferences.toml"


def saved_theme() -> str:
    """The theme the user chose last, else the default."""
    try:
        data = tomllib.loads(preferences_path().read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError):
        return DEFAULT_THEME
    theme = data.get("theme")
    return theme if isinstance(theme, str) and theme else DEFAULT_THEME


def save_theme(theme: str) -> None:
    """Remember `theme` for the next start (a failure to write is not the user's problem)."""
    path = preferences_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomically(path, tomli_w.dumps({"theme": theme}))
    except OSError:
        pass
