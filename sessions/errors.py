"""The session layer's errors, from the shared base in `catalogues.errors`."""

from __future__ import annotations

from catalogues.errors import CodesignError


class SessionError(CodesignError, ValueError):
    """A session spec file is missing, malformed, or has unknown or wrongly typed keys."""


class StoreError(CodesignError, RuntimeError):
    """The result store is locked, corrupt, or written by a newer version."""
