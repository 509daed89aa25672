"""What `codesign-tui` says of a bug: one stderr line naming the file that holds the traceback.

An exception that is none of the user-facing errors (`codesign.errors.CodesignError`, usage,
Ctrl-C) is a bug in codesign-tui. A user who meets one sees one line, with the exception, and the
file to attach to a report. A run it stopped is stored as failed, with the stages that finished
(`sessions.runs.pipeline`). The traceback goes to a file, not to the terminal: SSH users
scroll a terminal badly.
"""

from __future__ import annotations

import os
import tempfile
import traceback
from datetime import UTC, datetime
from pathlib import Path

from app.cli_render import report_error
from app.exit_codes import ExitCode

TRACEBACK_FOLDER_VARIABLE = "CODESIGN_TUI_CRASH_DIR"
"""Environment variable naming the folder for tracebacks (default: the temporary folder)."""


def report_internal_error(error: BaseException) -> ExitCode:
    """Save `error`'s traceback, say so in one line, and return `ExitCode.INTERNAL`."""
    summary = f"{type(error).__name__}: {error}".strip().rstrip(":")
    try:
        path = save_traceback(error)
    except OSError as problem:  # a full disk, a read-only /tmp: the line still gets out
        where = f"its traceback could not be saved ({problem.strerror or problem})"
    else:
        where = f"its traceback is in {path}"
    report_error(
        f"internal error: {summary}. This is a bug in codesign-tui: {where}; please report it "
        "with that file. A run it stopped is stored as failed, with the stages that finished."
    )
    return ExitCode.INTERNAL


def save_traceback(error: BaseException) -> Path:
    """Write `error`'s traceback to a new file in the crash folder; return its path.

    Raises:
        OSError: The folder or the file cannot be written.
    """
    folder = Path(os.environ.get(TRACEBACK_FOLDER_VARIABLE) or tempfile.gettempdir())
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    prefix = f"codesign-tui-crash-{stamp}-"
    handle, name = tempfile.mkstemp(prefix=prefix, suffix=".txt", dir=folder)
    with os.fdopen(handle, "w", encoding="utf-8") as file:
        file.write("".join(traceback.format_exception(error)))
    return Path(name)
