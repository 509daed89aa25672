"""The designer's session without a UI: the spec, its file, edits, open and save, runs.

A front end (the Textual screen, a script, a test) holds one `SessionController`, calls its
methods for what the user does and shows what they leave in its attributes. Every edit marks
the session dirty; saving clears it. Task, settings, payload-frame and robot edits can be
undone and redone (`undo`, `redo`; `sessions.controller.undo`); opening a session starts its
history afresh. Runs and studies go through the injected `Runner`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Collection
from enum import StrEnum
from pathlib import Path

from catalogues.records import Catalogue
from codesign.errors import CodesignError
from codesign.model.robot import RobotModel
from sessions.controller import tasks as task_edits
from sessions.controller.edits import payload_frames, swap_robot, with_payload_frame
from sessions.controller.runner import RunJob, Runner, StudyJob, is_running
from sessions.controller.undo import EditHistory, Snapshot
from sessions.errors import SessionError
from sessions.runs.inputs import check_session_size, load_session_robot
from sessions.runs.pipeline import Stage
from sessions.runs.session_catalogue import session_parts
from sessions.runs.studies import (
    DEFAULT_VALUES,
    StudyKind,
    check_study_size,
    check_study_values,
)
from sessions.spec import GeneratedTasks, ListedTask, SessionSpec, TasksSpec
from sessions.store import store_path_for
from sessions.store_copy import copy_store
from sessions.toml_io import load_session, save_session, session_from_text

APP_KNOBS = ("N_t (2 Tasks)", "N_p (3 Settings)")
"""What sets N_t and N_p in the designer, for the advice of a size refusal (the CLI names its
options instead)."""


class Opened(StrEnum):
    """What `SessionController.open` opened."""

    SESSION = "session"
    ROBOT = "robot"
    """A URDF, put into the current session."""


class SessionController:
    """One designer session: its spec, file, robot and catalogue, and the runs on it.

    Args:
        spec: The session.
        path: The file it was loaded from (None: not saved yet).
        runner: What runs the pipeline and the studies.

    Attributes:
        robot: The session's robot; None when it cannot be loaded (see `robot_error`).
        robot_error: Why the robot of the last session change cannot be loaded.
    """

    def __init__(self, spec: SessionSpec, path: Path | None, *, runner: Runner) -> None:
        self.runner = runner
        self.spec, self.path, self.dirty = spec, path, False
        self.robot: RobotModel | None = None
        self.robot_error: CodesignError | None = None
        self.save_note: str | None = None
        """What the last `save` did with the session's runs (None: nothing to say)."""
        self.robot_note: str | None = None
        """What `open` changed beyond the robot (e.g. the payload frame), for the user."""
        self._parts: tuple[tuple[Path, ...], Catalogue] | None = None
        self._run: RunJob | None = None
        self._study: StudyJob | None = None
        self.opened = 0
        """How many other session files were opened: a job keeps the number it started under,
        so that its outcome, arriving after another session was opened, is not taken for the
        new session's (`owns`)."""
        self.history = EditHistory()
        self._saved = spec
        """The session as its file holds it (undoing back to it clears `dirty`)."""
        self.adopt(spec, path)

    # -- the session ---------------------------------------------------------------------

    def adopt(self, spec: SessionSpec, path: Path | None, *, dirty: bool = False) -> None:
        """Make `spec` (loaded from `path`; None: not saved) the session and load its robot."""
        self.spec, self.path, self.dirty = spec, path, dirty
        if not dirty:
            self._saved = spec
        try:
            self.robot, self.robot_error = load_session_robot(spec), None
        except CodesignError as error:
            self.robot, self.robot_error = None, error

    @property
    def store_path(self) -> Path | None:
        """Where this session's runs are stored (None until it is saved)."""
        return store_path_for(self.path) if self.path is not None else None

    @property
    def catalogue_files(self) -> tuple[Path, ...]:
        """The user's catalogue files the session names (beside the bundled ones)."""
        return tuple(ref.path for ref in self.spec.catalogue.extra_files)

    def catalogue(self) -> Catalogue:
        """The session's catalogue: the bundled parts plus `catalogue.extra_files` (read once
        per list of files).

        Raises:
            CatalogueError: A file is missing or malformed; the message names it.
        """
        files = self.catalogue_files
        if self._parts is None or self._parts[0] != files:
            self._parts = (files, session_parts(self.spec))
        return self._parts[1]

    def _snapshot(self, edit: str) -> Snapshot:
        return Snapshot(self.spec, self.robot, edit)

    def _edited(self, spec: SessionSpec, edit: str, *, merge: bool = False) -> None:
        self.history.record(self._snapshot(edit), merge=merge)
        self.spec, self.dirty = spec, True

    def edit_settings(self, spec: SessionSpec, field: str = "settings") -> None:
        """The form changed settings; `spec` passed `edits.check_settings` (robot unchanged).

        `field` names the field edited: consecutive edits of one field undo as one step.
        """
        self._edited(spec, field, merge=True)

    def set_tasks(self, tasks: TasksSpec, edit: str = "tasks") -> None:
        """Replace the whole task set."""
        self._edited(dataclasses.replace(self.spec, tasks=tasks), edit)

    def add_task(self, task: ListedTask) -> None:
        """List `task` after the listed tasks."""
        self.set_tasks(task_edits.add_task(self.spec.tasks, task), "add a task")

    def replace_task(self, index: int, task: ListedTask) -> None:
        """Replace task `index` (0-based; a generated one lists all generated tasks)."""
        tasks = task_edits.replace_task(self.spec.tasks, self.robot, index, task)
        self.set_tasks(tasks, f"edit task {index + 1}")

    def delete_task(self, index: int) -> None:
        """Delete task `index`. Raises SessionError for the session's only task."""
        tasks = task_edits.delete_task(self.spec.tasks, self.robot, index)
        self.set_tasks(tasks, f"delete task {index + 1}")

    def duplicate_task(self, index: int) -> None:
        """Insert a copy of task `index` after it."""
        tasks = task_edits.duplicate_task(self.spec.tasks, self.robot, index)
        self.set_tasks(tasks, f"duplicate task {index + 1}")

    def generate_tasks(self, generate: GeneratedTasks) -> None:
        """Replace the generated tasks. Raises CodesignError when they cannot be drawn."""
        robot = self._loaded_robot()
        tasks = task_edits.generate_tasks(self.spec.tasks, robot, generate)
        self.set_tasks(tasks, "generate tasks")

    @property
    def can_undo(self) -> bool:
        return bool(self.history.undo_steps)

    @property
    def can_redo(self) -> bool:
        return bool(self.history.redo_steps)

    def undo(self) -> str | None:
        """Go back one edit; returns what it was (None: nothing to undo)."""
        return self._restore(self.history.undo(self._snapshot("")))

    def redo(self) -> str | None:
        """Do again the edit undone last; returns what it was (None: nothing to redo)."""
        return self._restore(self.history.redo(self._snapshot("")))

    def _restore(self, step: Snapshot | None) -> str | None:
        if step is None:
            return None
        self.spec, self.robot, self.robot_error = step.spec, step.robot, None
        self.dirty = step.spec != self._saved
        return step.edit

    def _loaded_robot(self) -> RobotModel:
        if self.robot is None:
            raise SessionError("Load a robot first", hint="open a URDF (Ctrl+O)")
        return self.robot

    def set_payload_frame(self, frame: str) -> None:
        """Carry the payload on link `frame` (the robot is reloaded)."""
        self.history.record(self._snapshot(f"payload frame {frame}"))
        self.adopt(with_payload_frame(self.spec, frame), self.path, dirty=True)

    def swap_robot(self, urdf: Path) -> str | None:
        """Put the robot in `urdf` into the session (`edits.swap_robot` says what changes).

        The new robot is loaded before anything changes: a URDF that cannot be used raises and
        leaves the session, its tasks and its robot exactly as they were. A URDF without the
        session's payload frame gets its first candidate link (leaf links first); the returned
        note says so (None when the frame was kept).

        Raises:
            CodesignError: The URDF cannot be loaded (the session is unchanged).
        """
        path = urdf.expanduser().absolute()
        spec, note = swap_robot(self.spec, path), None
        robot_spec = spec.robot
        frames = payload_frames(spec, path)
        if frames and robot_spec.payload_frame not in frames:
            note = (
                f"{path.name} has no frame '{robot_spec.payload_frame}': the payload now sits "
                f"at '{frames[0]}' (press p in the Robot tab to choose another)"
            )
            spec = with_payload_frame(spec, frames[0])
        robot = load_session_robot(spec)
        self.history.record(self._snapshot(f"robot {path.name}"))
        self.spec, self.dirty = spec, True
        self.robot, self.robot_error = robot, None
        return note

    def recall(self, spec_toml: str, run_id: int) -> None:
        """Take the settings a stored run was started with (the session keeps its file).

        Raises:
            CodesignError: The stored text is no longer a valid session.
        """
        base = self.path.parent if self.path is not None else None
        spec = session_from_text(spec_toml, f"run {run_id}", base_dir=base)
        self.history.record(self._snapshot(f"settings of run {run_id}"))
        self.adopt(spec, self.path, dirty=True)

    # -- open and save -------------------------------------------------------------------

    def open(self, path: Path) -> Opened:
        """Open a session file, or put a URDF (`.urdf`) into the current session.

        Opening a session file cancels the run and the study going on (they were the session
        left's; their outcomes still arrive, and `owns` tells them apart).

        Raises:
            CodesignError: The session file cannot be read, or the URDF cannot be loaded (the
                session is then unchanged, its run and study go on). A session whose own robot
                cannot be loaded opens, with the error in `robot_error`.
        """
        if path.suffix == ".urdf":
            self.robot_note = self.swap_robot(path)
            return Opened.ROBOT
        spec = load_session(path)
        self.stop()  # the run and study of the session left end there (stored as cancelled)
        self.opened += 1
        self.adopt(spec, path.expanduser().absolute())
        self.history.clear()
        return Opened.SESSION

    def save(self, path: Path) -> Path:
        """Write the session atomically to `path`, make it the session's file, and return it.

        Saved under a new name, the session takes its runs along: its result store is copied
        next to the new file when none is there yet (`save_note` says what happened to them).

        Raises:
            CodesignError: The file cannot be written (the store copy failing raises too, after
                the session was saved).
        """
        path = path.expanduser().absolute()
        before = self.store_path
        save_session(self.spec, path)
        self.spec, self.path, self.dirty = load_session(path), path, False
        self._saved = self.spec
        self.save_note = self._move_runs(before, store_path_for(path))
        return path

    @staticmethod
    def _move_runs(before: Path | None, after: Path) -> str | None:
        """Copy the runs of the store at `before` to `after`; what to tell the user, if any."""
        if before is None or before == after or not before.exists():
            return None
        if after.exists():
            return (
                f"History now shows {after.name}, already there; the earlier runs stay in {before}"
            )
        runs = copy_store(before, after)
        return f"{runs} run{'s' if runs != 1 else ''} copied to {after.name}"

    # -- runs and studies ----------------------------------------------------------------

    @property
    def running(self) -> bool:
        """Whether an accepted run has not returned yet."""
        return is_running(self._run)

    @property
    def studying(self) -> bool:
        """Whether an accepted study has not returned yet."""
        return is_running(self._study)

    def start_run(self, skip: Collection[Stage]) -> RunJob:
        """Accept a run of the session, skipping `skip`; execute the job on a worker thread.

        Raises:
            SessionError: A run is going on.
            CodesignError: The session is too large for this machine, or its robot is bad.
        """
        if self.running:
            raise SessionError("A run is already going on", hint="cancel it first (F6)")
        size = check_session_size(
            self.spec, knobs=APP_KNOBS, selection=Stage.SELECT not in frozenset(skip)
        )
        self._run = RunJob(
            self.spec,
            self.store_path,
            frozenset(skip),
            size.warning,
            self.runner,
            session=self.opened,
        )
        return self._run

    def cancel_run(self) -> bool:
        """Ask the run to stop at its next iteration; False when none is going on."""
        if not self.running or self._run is None:
            return False
        self._run.cancel.set()
        return True

    def start_study(self, kind: StudyKind, values: tuple[float, ...] | None) -> StudyJob:
        """Accept a study of `kind` over `values` (None: the defaults).

        Raises:
            SessionError: A study is going on.
            CodesignError: The study's largest point is too large, or the robot is bad.
        """
        if self.studying:
            raise SessionError("A study is already going on", hint="cancel it first (c)")
        if values is not None:
            check_study_values(self.spec, kind, values)
        size = check_study_size(self.spec, kind, values, workers=1, knobs=APP_KNOBS)
        if kind is StudyKind.SINGLE:
            total = None
        else:
            total = len(values) if values is not None else len(DEFAULT_VALUES[kind])
        names = self.robot.joint_names if self.robot is not None else ()
        self._study = StudyJob(
            self.spec,
            self.store_path,
            kind,
            values,
            total,
            names,
            size.warning,
            self.runner,
            session=self.opened,
        )
        return self._study

    def cancel_study(self) -> bool:
        """Ask the study to stop after its current point; False when none is going on."""
        if not self.studying or self._study is None:
            return False
        self._study.cancel.set()
        return True

    def owns(self, job: RunJob | StudyJob) -> bool:
        """Whether `job` ran on the session open now (not on one left since)."""
        return job.session == self.opened

    def stop(self) -> None:
        """Stop the run and the study at their next iteration (the front end is closing)."""
        for job in (self._run, self._study):
            if job is not None:
                job.cancel.set()
