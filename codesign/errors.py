"""Errors a user can act on.

Every error that bad input, a missing file or a broken environment can cause derives from
`CodesignError` and carries a one-line message that names the file or field at fault plus a hint
saying what to do. Front ends map these to exit codes (CLI) or dialogs (TUI); nothing else should
reach a user as a traceback.
"""

from __future__ import annotations


class CodesignError(Exception):
    """Base for every error a user can act on."""

    def __init__(self, message: str, *, hint: str = "") -> None:
        super().__init__(message)
        self.message, self.hint = message, hint

    def __str__(self) -> str:
        return f"{self.message} ({self.hint})" if self.hint else self.message


class RobotModelError(CodesignError, ValueError):
    """The URDF cannot be used: missing, malformed, or outside what the method supports."""


class CatalogueError(CodesignError, ValueError):
    """A component catalogue file is missing, malformed or inconsistent."""


class TaskError(CodesignError, ValueError):
    """A task or a problem setting is invalid (out of limits, unreachable, bad weight)."""


class SessionError(CodesignError, ValueError):
    """A session spec file is missing, malformed, or has unknown or wrongly typed keys."""


class StoreError(CodesignError, RuntimeError):
    """The result store is locked, corrupt, or written by a newer version."""


class SelectionError(CodesignError, ValueError):
    """Component selection cannot proceed (e.g. no catalogue part near the optimum)."""


class EnvironmentProblem(CodesignError, RuntimeError):
    """A dependency or the machine itself is not usable (missing solver, no cores...)."""
