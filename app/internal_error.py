"""What `codesign-tui` says of a bug: one stderr line naming the file that holds the traceback.

An exception that is none of the user-facing errors (`codesign.errors.CodesignError`, usage,
Ctrl-C) is a bug in codesign-tui. A user who meets one sees one line, with the exception, and the
file to attach to a report (`sessions.crash_reports`). A run it stopped is stored as failed,
with the stages that finished (`sessions.runs.pipeline`).
"""

from __future__ import annotations

from app.cli_render import report_error
from app.exit_codes import ExitCode
from sessions.crash_reports import where_saved


def report_internal_error(error: BaseException) -> ExitCode:
    """Save `error`'s traceback, say so in one line, and return `ExitCode.INTERNAL`."""
    summary = f"{type(error).__name__}: {error}".strip().rstrip(":")
    report_error(
        f"internal error: {summary}. This is a bug in codesign-tui: {where_saved(error)}; please "
        "report it with that file. A run it stopped is stored as failed, with the stages that "
        "finished."
    )
    return ExitCode.INTERNAL
