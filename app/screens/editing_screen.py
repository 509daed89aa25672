"""What every view of the designer shares: the session's controller, its edits with undo and
redo, and opening and saving it. `MainScreen` adds the views, the runs and the studies."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from textual import on, work
from textual.screen import Screen
from textual.widgets import Input

from app.dialogs.confirm_dialog import ConfirmDialog
from app.dialogs.error_dialog import ErrorDialog
from app.dialogs.path_dialog import PathDialog
from app.dialogs.urdf_choice_dialog import UrdfChoice, UrdfChoiceDialog
from app.leave_question import RUN_GOING_ON, STUDY_GOING_ON, UNSAVED, question_source
from app.widgets.history_panel import HistoryPanel
from app.widgets.robot_panel import RobotPanel
from app.widgets.settings_panel import SettingsPanel
from app.widgets.tasks_panel import TasksPanel
from codesign.errors import CodesignError
from sessions.controller import Opened, SessionController
from sessions.new_session import NewSession, write_new_session


class EditingScreen(Screen[None]):
    """The session's edits, undo and redo, open and save, over a `SessionController`."""

    controller: SessionController

    def show_session(self) -> None:
        """The session or its robot changed: refresh every view (the subclass's views)."""
        raise NotImplementedError

    def session_opened(self) -> None:
        """Another session file was opened (after `show_session`): the subclass's results."""

    def _show_error(self, title: str, error: BaseException) -> None:
        self.app.push_screen(ErrorDialog.from_error(title, error))

    # -- edits ---------------------------------------------------------------------------

    def _edited(self) -> None:
        """The user changed the session (not its robot)."""
        self.query_one(SettingsPanel).spec = self.controller.spec  # next edit starts here
        self._update_title()

    def _update_title(self) -> None:
        controller = self.controller
        where = str(controller.path) if controller.path else "bundled example, not saved"
        self.title = f"codesign-tui: {controller.spec.name}{' *' if controller.dirty else ''}"
        self.sub_title = where

    def _edit_tasks(self, edit: Callable[[], None]) -> None:
        try:
            edit()
        except CodesignError as error:
            self.notify(error.message, severity="error")
            return
        self._edited()
        self.query_one(TasksPanel).show(self.controller.spec.tasks, self.controller.robot)

    @on(TasksPanel.TaskAdded)
    def _task_added(self, event: TasksPanel.TaskAdded) -> None:
        self._edit_tasks(lambda: self.controller.add_task(event.task))

    @on(TasksPanel.TaskReplaced)
    def _task_replaced(self, event: TasksPanel.TaskReplaced) -> None:
        self._edit_tasks(lambda: self.controller.replace_task(event.index, event.task))

    @on(TasksPanel.TaskDeleted)
    def _task_deleted(self, event: TasksPanel.TaskDeleted) -> None:
        self._edit_tasks(lambda: self.controller.delete_task(event.index))

    @on(TasksPanel.TaskDuplicated)
    def _task_duplicated(self, event: TasksPanel.TaskDuplicated) -> None:
        self._edit_tasks(lambda: self.controller.duplicate_task(event.index))

    @on(TasksPanel.TasksGenerated)
    def _tasks_generated(self, event: TasksPanel.TasksGenerated) -> None:
        self._edit_tasks(lambda: self.controller.generate_tasks(event.generate))

    @on(SettingsPanel.SettingsEdited)
    def _settings_edited(self, event: SettingsPanel.SettingsEdited) -> None:
        self.controller.edit_settings(event.spec, event.field)
        self._edited()
        self.query_one(RobotPanel).show(event.spec, self.controller.robot)

    @on(SettingsPanel.FieldLeft)
    def _field_left(self, event: SettingsPanel.FieldLeft) -> None:
        self.commit_settings((event.key,))

    def commit_settings(self, keys: tuple[str, ...] | None = None) -> None:
        """Put the settings fields' valid texts (of `keys`, None: all) into the session, as
        edits, before anything reads it (a run, a save, an undo)."""
        edits = self.query_one(SettingsPanel).commit(self.controller.spec, keys)
        for spec, label in edits:
            self.controller.edit_settings(spec, label)
        if edits:
            self._edited()
            self.query_one(RobotPanel).show(self.controller.spec, self.controller.robot)

    @on(RobotPanel.PayloadFrameChosen)
    def _payload_frame_chosen(self, event: RobotPanel.PayloadFrameChosen) -> None:
        self.controller.set_payload_frame(event.frame)
        self.show_session()
        self.notify(f"Payload frame: {event.frame}; save to keep it")

    @on(HistoryPanel.SettingsRecalled)
    def _recalled(self, event: HistoryPanel.SettingsRecalled) -> None:
        try:
            self.controller.recall(event.spec_toml, event.run_id)
        except CodesignError as error:
            self._show_error("Cannot use that run's settings", error)
            return
        self.show_session()
        self.notify(f"Loaded the settings of run {event.run_id}; save to keep them")

    def action_undo(self) -> None:
        """Go back one task, settings, payload-frame or robot edit (a field's text being typed
        is committed first, so that it is the edit undone)."""
        self.commit_settings()
        self._step(self.controller.undo(), "Undid", "Nothing to undo")

    def action_redo(self) -> None:
        """Do again the edit undone last."""
        self.commit_settings()
        self._step(self.controller.redo(), "Redid", "Nothing to redo")

    def _step(self, edit: str | None, done: str, nothing: str) -> None:
        # Out of any text field: the digits pressed next switch views, as before the edit.
        self.action_leave_field()
        if edit is None:
            self.notify(nothing)
            return
        self.show_session()
        self.notify(f"{done}: {edit}")

    def action_leave_field(self) -> None:
        """Take the focus off a text field (the subclass puts it on the view's content)."""
        if isinstance(self.focused, Input):
            self.set_focus(None)

    # -- open and save -------------------------------------------------------------------

    def action_open(self) -> None:
        """Ask for a session or a URDF and open it."""
        path = self.controller.path
        self.app.push_screen(
            PathDialog(
                "Open a session (.toml) or a robot (.urdf)",
                (".toml", ".urdf"),
                path.parent if path else Path.cwd(),
                must_exist=True,
            ),
            lambda path: self._picked(path) if path is not None else None,
        )

    def _picked(self, path: Path) -> None:
        """A path from the open dialog: a URDF asks what to make of it first."""
        if path.suffix != ".urdf":
            self.open_path(path)
            return

        def chosen(choice: UrdfChoice | None) -> None:
            if choice is UrdfChoice.INTO_SESSION:
                self.open_path(path)
            elif choice is UrdfChoice.NEW_SESSION:
                self.ask_new_session_path(path)

        self.app.push_screen(UrdfChoiceDialog(path), chosen)

    # -- a new session for a URDF (`codesign-tui new` from the open dialog) ----------------

    def ask_new_session_path(self, urdf: Path) -> None:
        """Ask where to write a new session for `urdf` (beside it by default), then write it
        (asking before replacing a file) and open it."""
        self.app.push_screen(
            PathDialog(
                f"Write a new session for {urdf.name} as",
                (".toml",),
                urdf.expanduser().absolute().with_suffix(".toml"),
                must_exist=False,
            ),
            lambda target: self._new_session_at(urdf, target) if target is not None else None,
        )

    def _new_session_at(self, urdf: Path, target: Path) -> None:
        if not target.exists():
            self._write_new_session(urdf, target, overwrite=False)
            return
        question = ConfirmDialog(
            "Replace the file?", f"{target.name} already exists in {target.parent}.", "Replace"
        )
        self.app.push_screen(
            question,
            lambda replace: (
                self._write_new_session(urdf, target, overwrite=True) if replace else None
            ),
        )

    def _write_new_session(self, urdf: Path, target: Path, *, overwrite: bool) -> None:
        self.notify(f"Writing a session for {urdf.name}: a gravity check over the catalogue...")
        self._new_session_worker(urdf, target, overwrite)

    @work(thread=True, group="new-session", exit_on_error=False)
    def _new_session_worker(self, urdf: Path, target: Path, overwrite: bool) -> None:
        """`write_new_session` off the UI thread (it takes seconds: catalogue fits per pass)."""
        try:
            path, session = write_new_session(urdf, target, overwrite=overwrite)
        except Exception as error:  # any failure is shown in a dialog, none is lost
            self.app.call_from_thread(
                self._show_error, f"No session written for {urdf.name}", error
            )
            return
        self.app.call_from_thread(self._new_session_written, path, session)

    def _new_session_written(self, path: Path, session: NewSession) -> None:
        for warning in session.warnings:
            self.notify(warning, severity="warning", timeout=10)
        survey = session.survey
        self.notify(
            f"Wrote {path}: {len(survey.actuated_joints)} joints, payload at {survey.payload_frame}"
        )
        self.open_path(path)

    def open_path(self, path: Path) -> None:
        """Open a session file (asking first when this one has unsaved changes), or put a URDF
        into the current session (an edit: nothing is dropped)."""
        lost = self.lost_on_leave() if path.suffix != ".urdf" else []
        if lost:
            question = question_source(f"Open {path.name}, leave this session", self.lost_on_leave)
            self.app.push_screen(
                ConfirmDialog.asking(question, "Open"),
                lambda drop: self._open(path) if drop else None,
            )
            return
        self._open(path)

    def reword_questions(self) -> None:
        """Work ended: reword the open leave questions (quit, open) to what is lost now."""
        for screen in self.app.screen_stack:
            if isinstance(screen, ConfirmDialog):
                screen.refresh_question()

    def lost_on_leave(self) -> list[str]:
        """What leaving this session (opening another, quitting) would end: its run and study
        (a run's outcome belongs to the session that started it, so they are cancelled) and
        its unsaved changes."""
        controller, lost = self.controller, []
        if controller.running:
            lost.append(RUN_GOING_ON)
        if controller.studying:
            lost.append(STUDY_GOING_ON)
        if controller.dirty:
            lost.append(UNSAVED)
        return lost

    def _open(self, path: Path) -> None:
        try:
            opened = self.controller.open(path)
        except CodesignError as error:
            self._show_error(f"Cannot open {path.name}", error)
            return
        self.show_session()
        if opened is Opened.SESSION:
            self.session_opened()
            self.notify(f"Opened {path}")
        elif self.controller.robot is not None:
            self.notify(f"Robot {path.name} loaded; listed tasks were dropped (new joints)")
            if self.controller.robot_note:
                self.notify(self.controller.robot_note, severity="warning", timeout=10)

    def action_save(self) -> None:
        """Save to the session's file; a session without one asks for a path."""
        if self.controller.path is None:
            self.action_save_as()
        else:
            self.save_to(self.controller.path)

    def action_save_as(self) -> None:
        """Ask for a path and save there."""
        start = self.controller.path or Path.cwd() / f"{self.controller.spec.name}.toml"
        self.app.push_screen(
            PathDialog("Save session as", (".toml",), start, must_exist=False),
            lambda path: self.save_to(path) if path is not None else None,
        )

    def _refused_settings(self, what: str) -> bool:
        """Whether a settings field holds a refused value; then say which and do nothing.

        A refused field keeps its last valid value in the session, so running or saving would
        use numbers the form does not show.
        """
        self.commit_settings()
        refused = self.query_one(SettingsPanel).refused
        if refused:
            self.notify(
                f"Not {what}: Settings refused {', '.join(refused)}; correct "
                f"{'it' if len(refused) == 1 else 'them'} first (3 Settings)",
                severity="error",
                timeout=10,
            )
        return bool(refused)

    def save_to(self, path: Path) -> None:
        """Write the session atomically to `path` and make it the session's file."""
        if self._refused_settings("saved"):
            return
        try:
            saved = self.controller.save(path)
        except CodesignError as error:
            self._show_error("Cannot save the session", error)
            saved = None
        self.query_one(HistoryPanel).show(self.controller.store_path)
        self._update_title()
        if saved is not None:
            note = self.controller.save_note
            self.notify(f"Saved {saved}" + (f"; {note}" if note else ""))
