"""The designer: one screen with a tab per view over a `SessionController`, which holds the
session and starts its runs and studies; the screen shows them and its workers relay them."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import ClassVar

from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.screen import Screen
from textual.widgets import Header, Input, TabbedContent, TabPane
from textual.worker import Worker, WorkerState

from app.dialogs.confirm_dialog import ConfirmDialog
from app.dialogs.error_dialog import ErrorDialog
from app.dialogs.path_dialog import PathDialog
from app.messages import RunFinished, StudyFinished
from app.run_worker import EventRelay, PointRelay
from app.screens.help_screen import HelpScreen
from app.widgets.history_panel import HistoryPanel
from app.widgets.key_footer import KeyFooter
from app.widgets.results_panel import ResultsPanel
from app.widgets.robot_panel import RobotPanel
from app.widgets.run_panel import RunPanel
from app.widgets.selection_panel import SelectionPanel
from app.widgets.settings_panel import SettingsPanel
from app.widgets.studies_panel import StudiesPanel
from app.widgets.tasks_panel import TasksPanel
from catalogues.records import Catalogue
from codesign.errors import CodesignError
from sessions.controller import Opened, RunJob, SessionController, StudyJob
from sessions.runs.pipeline import PipelineOutcome, Stage
from sessions.runs.studies import StudyKind, StudyResult

TABS = ("robot", "tasks", "settings", "run", "results", "selection", "history", "studies")
FOCUS_ON_TAB = {
    "robot": "#robot-joints",
    "tasks": "#tasks-table",
    "settings": "#settings-panel",
    "run": "#run-start",
    "results": "#results-panel",
    "selection": "#selection-panel",
    "history": "#history-runs",
    "studies": "#studies-kind",
}
"""The widget that takes the focus when a tab opens (so its keys work at once)."""
PANELS = {
    "tasks": TasksPanel,
    "run": RunPanel,
    "results": ResultsPanel,
    "selection": SelectionPanel,
    "history": HistoryPanel,
    "studies": StudiesPanel,
}


def _tab_binding(number: int, tab: str) -> Binding:
    return Binding(
        str(number),
        f"show_tab('{tab}')",
        tab.title(),
        show=False,
        id=f"tab.{tab}",
        tooltip=f"Show the {tab} view",
    )


class MainScreen(Screen[None]):
    """Robot, tasks, settings, run, results, selection, history and studies of one session."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("f1,question_mark", "help", "Help", id="help", tooltip="Keys and what they do"),
        Binding("ctrl+o", "open", "Open", id="open", tooltip="Open a session (.toml) or a URDF"),
        Binding("ctrl+s", "save", "Save", id="save", tooltip="Save the session"),
        Binding("f2", "save_as", "Save as", id="save_as", tooltip="Save the session elsewhere"),
        Binding("f5,ctrl+r", "run", "Run", id="run", tooltip="Run the pipeline on this session"),
        Binding("f6", "cancel", "Cancel", id="cancel", tooltip="Stop the running solve"),
        Binding(
            "escape",
            "leave_field",
            "Leave field",
            show=False,
            id="leave_field",
            tooltip="Leave the text field (digits then switch views again)",
        ),
        *(_tab_binding(number, tab) for number, tab in enumerate(TABS, start=1)),
    ]

    def __init__(self, controller: SessionController) -> None:
        super().__init__()
        self.controller = controller
        self.outcome: PipelineOutcome | None = None
        self._catalogue_files = controller.catalogue_files
        self._catalogue_error: CodesignError | None = None
        self._catalogue = self._load_catalogue()

    def compose(self) -> ComposeResult:
        yield Header()
        with TabbedContent(id="tabs"):
            with TabPane("1 Robot", id="robot"):
                yield RobotPanel(id="robot-panel")
            with TabPane("2 Tasks", id="tasks"):
                yield TasksPanel(id="tasks-panel")
            with TabPane("3 Settings", id="settings"):
                yield SettingsPanel(self._catalogue, id="settings-panel")
            with TabPane("4 Run", id="run"):
                yield RunPanel(id="run-panel")
            with TabPane("5 Results", id="results"):
                yield ResultsPanel(id="results-panel")
            with TabPane("6 Selection", id="selection"):
                yield SelectionPanel(id="selection-panel")
            with TabPane("7 History", id="history"):
                yield HistoryPanel(id="history-panel")
            with TabPane("8 Studies", id="studies"):
                yield StudiesPanel(id="studies-panel")
        yield KeyFooter()

    def on_mount(self) -> None:
        if self._catalogue_error is not None:
            self._show_error("The catalogue cannot be loaded", self._catalogue_error)
        self.show_session()

    def on_unmount(self) -> None:
        self.stop_work()

    def stop_work(self) -> None:
        """Stop a running solve and study at their next iteration (the app is closing)."""
        self.controller.stop()

    def _show_error(self, title: str, error: BaseException) -> None:
        self.app.push_screen(ErrorDialog.from_error(title, error))

    # -- the session ---------------------------------------------------------------------

    def _load_catalogue(self) -> Catalogue | None:
        """The session's catalogue, or None (keeping the error to show) when it is bad."""
        try:
            catalogue, self._catalogue_error = self.controller.catalogue(), None
        except CodesignError as error:
            catalogue, self._catalogue_error = None, error
        return catalogue

    def show_session(self) -> None:
        """The session or its robot changed: refresh every view from the controller."""
        controller = self.controller
        spec, robot, path = controller.spec, controller.robot, controller.path
        if controller.robot_error is not None:
            self._show_error("The robot cannot be loaded", controller.robot_error)
        if controller.catalogue_files != self._catalogue_files:
            self._catalogue_files = controller.catalogue_files
            self.query_one(SettingsPanel).set_catalogue(self._load_catalogue())
            if self._catalogue_error is not None:
                self._show_error("The catalogue cannot be loaded", self._catalogue_error)
        self.query_one(RobotPanel).show(spec, robot)
        self.query_one(TasksPanel).show(spec.tasks, robot)
        self.query_one(SettingsPanel).show(spec, robot.nv if robot else None)
        self.query_one(HistoryPanel).show(controller.store_path)
        self.query_one(SelectionPanel).export_folder = path.parent if path else Path.cwd()
        self.query_one(StudiesPanel).export_folder = path.parent if path else Path.cwd()
        self._update_title()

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
        self.controller.edit_settings(event.spec)
        self._edited()
        self.query_one(RobotPanel).show(event.spec, self.controller.robot)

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
            lambda path: self.open_path(path) if path is not None else None,
        )

    def open_path(self, path: Path) -> None:
        """Open a session file (asking first when this one has unsaved changes), or put a URDF
        into the current session (an edit: nothing is dropped)."""
        if path.suffix != ".urdf" and self.controller.dirty:
            question = ConfirmDialog(
                "Unsaved changes",
                f"Open {path.name} and drop the unsaved changes of this session?",
                "Open",
            )
            self.app.push_screen(question, lambda drop: self._open(path) if drop else None)
            return
        self._open(path)

    def _open(self, path: Path) -> None:
        try:
            opened = self.controller.open(path)
        except CodesignError as error:
            self._show_error(f"Cannot open {path.name}", error)
            return
        self.show_session()
        if opened is Opened.SESSION:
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
            return
        self.query_one(HistoryPanel).show(self.controller.store_path)
        self._update_title()
        self.notify(f"Saved {saved}")

    # -- navigation ----------------------------------------------------------------------

    def action_leave_field(self) -> None:
        """Take the focus off a text field, so that digit keys switch views again."""
        if isinstance(self.focused, Input):
            self.set_focus(None)

    def action_show_tab(self, tab: str) -> None:
        """Switch to one of the views."""
        self.query_one(TabbedContent).active = tab

    @on(TabbedContent.TabActivated)
    def _tab_opened(self, event: TabbedContent.TabActivated) -> None:
        tab = event.pane.id or ""
        if tab in FOCUS_ON_TAB:
            widget = self.query_one(FOCUS_ON_TAB[tab])
            if widget.focusable:
                widget.focus()
            else:
                self.query_one(f"#{tab}-panel").focus()

    def action_help(self) -> None:
        """Show the keys."""
        self.app.push_screen(HelpScreen())

    def run_panel_action(self, tab: str, action: str) -> None:
        """Show `tab` and run one of its panel's actions (used by the command palette)."""
        self.action_show_tab(tab)
        panel = self.query_one(PANELS[tab])
        self.call_after_refresh(panel.run_action, action)

    # -- running -------------------------------------------------------------------------

    def action_run(self) -> None:
        """Start the pipeline with the stages ticked on the Run tab."""
        self.start_run(self.query_one(RunPanel).skip)

    @on(RunPanel.RunRequested)
    def _run_requested(self, event: RunPanel.RunRequested) -> None:
        self.start_run(event.skip)

    def start_run(self, skip: frozenset[Stage]) -> None:
        """Launch the worker unless a run is going on."""
        if self.controller.running:
            self.notify("A run is already going on; cancel it first (F6)", severity="warning")
            return
        if self._refused_settings("started"):
            return
        try:
            job = self.controller.start_run(skip)
        except CodesignError as error:
            self._show_error("The run was not started", error)
            return
        if job.warning:
            self.notify(job.warning, severity="warning", timeout=10)
        panel = self.query_one(RunPanel)
        panel.begin(job.skip, job.spec.name)
        self.action_show_tab("run")
        self.run_worker_thread(job, EventRelay(panel.post_message))

    @work(thread=True, exclusive=True, exit_on_error=False, group="run")
    def run_worker_thread(self, job: RunJob, relay: EventRelay) -> PipelineOutcome:
        """Run the job in a thread; its events go to the Run tab, its outcome to the screen."""
        outcome = job.execute(relay)
        self.post_message(RunFinished(outcome))
        return outcome

    def action_cancel(self) -> None:
        """Ask the running solve to stop at its next iteration."""
        if not self.controller.cancel_run():
            self.notify("Nothing is running")
            return
        self.query_one(RunPanel).note("Cancel requested: stopping at the next iteration...")

    @on(RunPanel.CancelRequested)
    def _cancel_requested(self) -> None:
        self.action_cancel()

    @on(RunFinished)
    def _finished(self, message: RunFinished) -> None:
        outcome = self.outcome = message.outcome
        self.query_one(RunPanel).set_running(False)
        self.query_one(RunPanel).finished(outcome.status.value)
        self.query_one(ResultsPanel).show(outcome)
        self.query_one(SelectionPanel).show(outcome)
        self.query_one(HistoryPanel).show(self.controller.store_path)
        solve = outcome.codesign
        if outcome.status.value == "cancelled":
            self.notify(
                "Run cancelled" + (" (stored as cancelled)" if outcome.run_id else ""),
                severity="warning",
            )
        elif solve is not None and not solve.converged:
            self.notify(f"Co-design did not converge: {solve.status.value}", severity="warning")
        else:
            self.notify(f"Run {outcome.status.value}")

    # -- studies -------------------------------------------------------------------------

    @on(StudiesPanel.StudyRequested)
    def _study_requested(self, event: StudiesPanel.StudyRequested) -> None:
        self.start_study(event.kind, event.values)

    def start_study(self, kind: StudyKind, values: tuple[float, ...] | None) -> None:
        """Launch the study worker unless a study is going on."""
        if self.controller.studying:
            self.notify("A study is already going on; cancel it first (c)", severity="warning")
            return
        try:
            job = self.controller.start_study(kind, values)
        except CodesignError as error:
            self._show_error("The study was not started", error)
            return
        if job.warning:
            self.notify(job.warning, severity="warning", timeout=10)
        panel = self.query_one(StudiesPanel)
        panel.begin(kind, job.joint_names, job.total)
        self.action_show_tab("studies")
        self.study_worker_thread(job, PointRelay(panel.post_message))

    @work(thread=True, exclusive=True, exit_on_error=False, group="study")
    def study_worker_thread(self, job: StudyJob, relay: PointRelay) -> StudyResult:
        """Run the study in a thread; its points go to the Studies tab, its result here."""
        result = job.execute(relay)
        self.post_message(StudyFinished(result))
        return result

    @on(StudiesPanel.CancelRequested)
    def _study_cancel_requested(self) -> None:
        if not self.controller.cancel_study():
            self.notify("No study is running")
            return
        self.query_one(StudiesPanel).note("Cancel requested: stopping after the current point...")

    @on(StudyFinished)
    def _study_finished(self, message: StudyFinished) -> None:
        result = message.result
        self.query_one(StudiesPanel).finished(result)
        self.query_one(HistoryPanel).show(self.controller.store_path)
        self.notify(f"Study {result.kind.value}: {len(result.points)} points")

    @on(Worker.StateChanged)
    def _worker_changed(self, event: Worker.StateChanged) -> None:
        panel: RunPanel | StudiesPanel
        if event.worker.group == "study":
            panel, what = self.query_one(StudiesPanel), "study"
        elif event.worker.group == "run":
            panel, what = self.query_one(RunPanel), "run"
        else:
            return
        if event.state is WorkerState.ERROR:
            panel.set_running(False)
            panel.note(f"{what.title()} failed: {event.worker.error}")
            error = event.worker.error or RuntimeError("unknown error")
            self._show_error(f"The {what} failed", error)
        elif event.state is WorkerState.CANCELLED:
            panel.set_running(False)
