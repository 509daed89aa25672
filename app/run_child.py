"""The pipeline in a child process, so a solve holding the GIL cannot freeze the UI.

The child imports only the engine. It sends ("event", PipelineEvent), then one of
("outcome", PipelineOutcome) or ("error", kind, message, hint) through a multiprocessing queue,
and stops the solve when the parent sets `cancel`.
"""

from __future__ import annotations

import traceback
from collections.abc import Collection
from pathlib import Path
from typing import Any

from codesign.errors import CodesignError
from sessions import SessionSpec, open_store
from sessions.runs.pipeline import Stage, run_pipeline


def child_main(
    spec: SessionSpec,
    store_path: Path | None,
    skip: Collection[Stage],
    queue: Any,
    cancel: Any,
) -> None:
    """Run the pipeline and report through `queue` (runs in the child process)."""

    def send_event(event: object) -> None:
        queue.put(("event", event))

    try:
        if store_path is None:
            outcome = run_pipeline(spec, skip=skip, on_event=send_event, cancel=cancel.is_set)
        else:
            with open_store(store_path) as store:
                outcome = run_pipeline(
                    spec, store=store, skip=skip, on_event=send_event, cancel=cancel.is_set
                )
    except CodesignError as error:
        queue.put(("error", type(error).__name__, error.message, error.hint))
        return
    except Exception as error:  # report any failure to the parent instead of dying silently
        detail = "".join(traceback.format_exception_only(error)).strip()
        queue.put(("error", "", detail, "this is a bug in codesign-tui; please report it"))
        return
    queue.put(("outcome", outcome))
