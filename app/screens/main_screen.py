"""The designer: one screen with a tab per view over a `SessionController`, which holds the
session and starts its runs and studies; the screen shows them and its workers relay them."""

from __future__ import annotations

from itertools import chain
from pathlib import Path
from typing import ClassVar

from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.widgets import Header, Input, TabbedContent, TabPane
from textual.worker import Worker, WorkerState

from app.dialogs.notifications_dialog import NotificationsDialog
from app.export_actions import export_results, save_screenshot
from app.formatting import counted
from app.messages import RunFinished, StudyFinished
from app.run_worker import EventRelay, PointRelay
from app.screens.help_screen import HelpScreen
from app.screens.shown_run_screen import ShownRunScreen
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
from codesign.errors import CodesignError, OutOfReachError
from sessions.controller import RunJob, SessionController, StudyJob
from sessions.runs.pipeline import PipelineOutcome, Stage
from sessions.runs.studies import StudyKind, StudyResult

TABS = ("robot", "tasks", "settings", "run", "results", "selection", "history", "studies")
FOCUS_ON_TAB = {
    "robot": "#robot-joints",
    "tasks": "#tasks-table",
    "settings": "#settings-panel",
    "run": "#run-start, #run-cancel",
    "results": "#results-panel",
    "selection": "#selection-panel",
    "history": "#history-runs",
    "studies": "#studies-kind",
}
"""The widget that takes the focus when a tab opens (so its keys work at once): the first of
the selector's that can take it (Run's button is disabled while a run goes on, Cancel then)."""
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


class MainScreen(ShownRunScreen):
    """Robot, tasks, settings, run, results, selection, history and studies of one session."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("f1,question_mark", "help", "Help", id="help", tooltip="Keys and what they do"),
        Binding("ctrl+o", "open", "Open", id="open", tooltip="Open a session (.toml) or a URDF"),
        Binding(
            "ctrl+n",
            "notifications",
            "Notifications",
            show=False,
            id="notifications",
            tooltip="List every notification (toasts show two at a time, none over a dialog)",
        ),
        Binding("ctrl+s", "save", "Save", id="save", tooltip="Save the session"),
        Binding("f2", "save_as", "Save as", id="save_as", tooltip="Save the session elsewhere"),
        Binding("f5,ctrl+r", "run", "Run", id="run", tooltip="Run the pipeline on this session"),
        Binding("f6", "cancel", "Cancel", id="cancel", tooltip="Stop the running solve"),
        Binding("ctrl+z", "undo", "Undo", show=False, id="undo", tooltip="Undo the last edit"),
        Binding(
            "ctrl+y,ctrl+shift+z",
            "redo",
            "Redo",
            show=False,
            id="redo",
            tooltip="Redo the edit undone last",
        ),
        Binding(
            "ctrl+e",
            "export_results",
            "Export results",
            show=False,
            id="export_results",
            tooltip="Write Table I, the design and the per-task results (Markdown or CSV)",
        ),
        Binding(
            "f12",
            "screenshot",
            "Screenshot",
            show=False,
            id="screenshot",
            tooltip="Save an SVG screenshot of the screen next to the session",
        ),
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
        self.show_latest_run()

    def on_unmount(self) -> None:
        self.stop_work()

    def stop_work(self) -> None:
        """Stop a running solve and study at their next iteration (the app is closing)."""
        self.controller.stop()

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

    # -- navigation ----------------------------------------------------------------------

    def action_leave_field(self) -> None:
        """Take the focus off a text field onto the tab's main content (its table, list or
        form), so that digit keys switch views and the tab's keys work at once."""
        if not isinstance(self.focused, Input):
            return
        tab = self.query_one(TabbedContent).active
        pane = self.query_one(f"#{tab}", TabPane)
        candidates = chain(self.query(FOCUS_ON_TAB.get(tab, f"#{tab}")), pane.query("*"))
        widget = next((w for w in candidates if w.focusable and not isinstance(w, Input)), None)
        self.set_focus(widget)

    def action_show_tab(self, tab: str) -> None:
        """Switch to one of the views and focus it at once, so that a key typed right after
        the digit (2 then a) reaches the new view, not the one being left."""
        tabbed = self.query_one(TabbedContent)
        tabbed.active = tab
        self._focus_view(tabbed.get_pane(tab))

    @on(TabbedContent.TabActivated)
    def _tab_opened(self, event: TabbedContent.TabActivated) -> None:
        self._focus_view(event.pane)

    def _focus_view(self, pane: TabPane) -> None:
        tab = pane.id or ""
        if tab not in FOCUS_ON_TAB:
            return
        candidates = chain(self.query(FOCUS_ON_TAB[tab]), pane.query("*"))
        widget = next((w for w in candidates if w.focusable), None)  # lazily: the first
        # The focus must leave the pane being hidden (None): TabbedContent would switch back.
        if widget is not self.focused:
            self.set_focus(widget)

    def _work_folder(self) -> Path:
        """Where exports go first: the session's folder, else the working directory."""
        return self.controller.path.parent if self.controller.path else Path.cwd()

    def action_export_results(self) -> None:
        """Ask for a .md or .csv path and write the last run's tables there."""
        export_results(self, self.outcome, self._work_folder())

    def action_screenshot(self) -> None:
        """Save the screen as SVG next to the session."""
        save_screenshot(self.app, self._work_folder())

    def action_notifications(self) -> None:
        """List every notification of this app session."""
        from app.main import CodesignApp  # the app imports this screen

        log = self.app.notification_log if isinstance(self.app, CodesignApp) else []
        self.app.push_screen(NotificationsDialog(log))

    def action_help(self) -> None:
        """Show the keys, those of the current view first."""
        self.app.push_screen(HelpScreen(self.query_one(TabbedContent).active))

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
        self.run_worker_thread(job, EventRelay(panel, self))

    @work(thread=True, exclusive=True, exit_on_error=False, group="run")
    def run_worker_thread(self, job: RunJob, relay: EventRelay) -> PipelineOutcome:
        """Run the job in a thread; its events go to the Run tab, its outcome to the screen."""
        outcome = job.execute(relay)
        relay.finished(outcome, job)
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
        outcome = message.outcome
        self.reword_questions()  # a quit or open question must not offer to cancel it
        self.query_one(RunPanel).set_running(False)
        self.query_one(RunPanel).finished(outcome.status.value)
        if not self.controller.owns(message.job):
            self._left_job_ended("run", message.job.spec.name, outcome.status.value, outcome.run_id)
            return
        self.outcome = outcome
        self.query_one(ResultsPanel).show(outcome)
        self.query_one(SelectionPanel).show(outcome)
        self.query_one(HistoryPanel).show(self.controller.store_path)
        solve = outcome.codesign
        if outcome.status.value == "cancelled":
            warning = self.query_one(ResultsPanel).warnings.not_optimum
            self.notify(
                "Run cancelled"
                + (" (stored as cancelled)" if outcome.run_id else "")
                + (f"; {warning}" if warning else ""),
                severity="warning",
                timeout=10,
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
        if self._refused_settings("started"):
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
        self.study_worker_thread(job, PointRelay(panel, self))

    @work(thread=True, exclusive=True, exit_on_error=False, group="study")
    def study_worker_thread(self, job: StudyJob, relay: PointRelay) -> StudyResult:
        """Run the study in a thread; its points go to the Studies tab, its result here."""
        result = job.execute(relay)
        relay.finished(result, job)
        return result

    @on(StudiesPanel.CancelRequested)
    def _study_cancel_requested(self) -> None:
        if not self.controller.cancel_study():
            self.notify("No study is running")
            return
        self.query_one(StudiesPanel).note(
            "Cancel requested: stopping, the point in progress is dropped"
        )

    @on(StudyFinished)
    def _study_finished(self, message: StudyFinished) -> None:
        result = message.result
        self.reword_questions()
        if not self.controller.owns(message.job):
            self.query_one(StudiesPanel).clear()
            status = "cancelled" if message.job.cancel.is_set() else "finished"
            status += f" with {counted(len(result.points), 'point')}"
            self._left_job_ended("study", message.job.spec.name, status, result.run_id)
            return
        self.query_one(StudiesPanel).finished(result)
        self.query_one(HistoryPanel).show(self.controller.store_path)
        self.notify(f"Study {result.kind.value}: {counted(len(result.points), 'point')}")

    def _left_job_ended(self, what: str, session: str, status: str, run_id: int | None) -> None:
        """A run or study of a session left since (opening another cancelled it) returned:
        say so, and keep its outcome out of this session's views."""
        where = f"stored as run {run_id} of '{session}'" if run_id is not None else "not stored"
        self.notify(
            f"The {what} of session '{session}' ended {status} ({where}); not shown here",
            severity="warning",
            timeout=10,
        )

    @on(Worker.StateChanged)
    def _worker_changed(self, event: Worker.StateChanged) -> None:
        panel: RunPanel | StudiesPanel
        if event.worker.group == "study":
            panel, what = self.query_one(StudiesPanel), "study"
        elif event.worker.group == "run":
            panel, what = self.query_one(RunPanel), "run"
        else:
            return
        if event.state in (WorkerState.ERROR, WorkerState.CANCELLED):
            self.reword_questions()
        if event.state is WorkerState.ERROR:
            panel.set_running(False)
            panel.note(f"{what.title()} failed: {event.worker.error}")
            error = event.worker.error or RuntimeError("unknown error")
            refused = isinstance(error, OutOfReachError)  # checked before anything is built
            if isinstance(panel, RunPanel):  # its phase line and stages must not look alive
                panel.stopped("not started" if refused else "failed")
            self._show_error(f"The {what} {'was not started' if refused else 'failed'}", error)
        elif event.state is WorkerState.CANCELLED:
            panel.set_running(False)
