"""Where a bug's traceback goes: a new file a one-line error can name.

A user who meets a bug (an exception none of the user-facing errors) sees one line in the batch's
stderr or the app's dialog, naming this file to attach to a report; the traceback itself would
not fit either, and SSH users scroll a terminal badly.
"""

from __future__ import annotations

import os
import tempfile
import traceback
from datetime import UTC, datetime
from pathlib import Path

CRASH_FOLDER_VARIABLE = "CODESIGN_TUI_CRASH_DIR"
"""Environment variable naming the folder for tracebacks (default: the temporary folder)."""


def save_traceback(error: BaseException) -> Path:
    """Write `error`'s traceback to a new file in the crash folder; return its path.

    Raises:
        OSError: The folder or the file cannot be written.
    """
    folder = Path(os.environ.get(CRASH_FOLDER_VARIABLE) or tempfile.gettempdir())
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    prefix = f"codesign-tui-crash-{stamp}-"
    handle, name = tempfile.mkstemp(prefix=prefix, suffix=".txt", dir=folder)
    with os.fdopen(handle, "w", encoding="utf-8") as file:
        file.write("".join(traceback.format_exception(error)))
    return Path(name)


def where_saved(error: BaseException) -> str:
    """Save `error`'s traceback and say where, or why it could not be saved (a full disk)."""
    try:
        path = save_traceback(error)
    except OSError as problem:
        return f"its traceback could not be saved ({problem.strerror or problem})"
    return f"its traceback is in {path}"
