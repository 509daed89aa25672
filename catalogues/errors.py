"""The base of every error a user can act on, and the catalogue's own.

It lives in the lowest layer so that every package (catalogues, codesign, sessions, app) raises
from one base: each error carries a one-line message naming the file or field at fault and a
hint saying what to do. Front ends map them to exit codes (CLI) or dialogs (TUI); nothing else
should reach a user as a traceback. Each package defines its own subclasses
(`codesign.errors`, `sessions.errors`).
"""

from __future__ import annotations


class CodesignError(Exception):
    """Base for every error a user can act on."""

    def __init__(self, message: str, *, hint: str = "") -> None:
        super().__init__(message)
        self.message, self.hint = message, hint

    def __str__(self) -> str:
        return f"{self.message} ({self.hint})" if self.hint else self.message


class CatalogueError(CodesignError, ValueError):
    """A component catalogue file is missing, malformed or inconsistent."""
