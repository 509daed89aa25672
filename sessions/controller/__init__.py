"""The designer's session controller: edits, open and save, runs and studies, without a UI."""

from __future__ import annotations

from sessions.controller.edits import (
    check_settings,
    payload_frames,
    swap_robot,
    with_payload_frame,
)
from sessions.controller.runner import PointCallback, RunJob, Runner, StudyJob
from sessions.controller.session import Opened, SessionController
from sessions.controller.tasks import expanded_tasks, generated_tasks, new_task

__all__ = [
    "Opened",
    "PointCallback",
    "RunJob",
    "Runner",
    "SessionController",
    "StudyJob",
    "check_settings",
    "expanded_tasks",
    "generated_tasks",
    "new_task",
    "payload_frames",
    "swap_robot",
    "with_payload_frame",
]
