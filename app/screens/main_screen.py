"""The designer: one screen with a tab per view; it owns the session and runs the pipeline."""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable
from contextlib import nullcontext
from pathlib import Path
from typing import ClassVar

from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.screen import Screen
from textual.widgets import Footer, Header, TabbedContent, TabPane
from textual.worker import Worker, WorkerState

from app.dialogs.error_dialog import ErrorDialog
from app.dialogs.path_dialog import PathDialog
from app.messages import (
    RunFinished,
    RunIterated,
    RunStageChanged,
    RunStageProgressed,
    StudyFinished,
    StudyPointFinished,
)
from app.run_worker import run_session
from app.screens.help_screen import HelpScreen
from app.widgets.history_panel import HistoryPanel
from app.widgets.results_panel import ResultsPanel
from app.widgets.robot_panel import RobotPanel
from app.widgets.run_panel import RunPanel
from app.widgets.selection_panel import SelectionPanel
from app.widgets.settings_panel import SettingsPanel
from app.widgets.studies_panel import StudiesPanel
from app.widgets.tasks_panel import TasksPanel
from catalogues.loading import load_catalogue
from codesign.errors import CodesignError
from codesign.model.robot import RobotModel
from codesign.ocp.size import SizeCheck
from sessions import (
    GeneratedTasks,
    SessionSpec,
    TasksSpec,
    load_session,
    open_store,
    save_session,
    session_from_text,
)
from sessions.runs.inputs import check_session_size, load_session_robot
from sessions.runs.pipeline import PipelineOutcome, Stage, StageStarted
from sessions.runs.studies import (
    DEFAULT_VALUES,
    StudyKind,
    StudyPoint,
    StudyResult,
    check_study_size,
    run_study,
)
from sessions.store import store_path_for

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
        Binding("f6,x", "cancel", "Cancel run", id="cancel", tooltip="Stop the running solve"),
        *(_tab_binding(number, tab) for number, tab in enumerate(TABS, start=1)),
    ]

    def __init__(self, spec: SessionSpec, session_path: Path | None) -> None:
        super().__init__()
        self.spec, self.session_path = spec, session_path
        self.robot: RobotModel | None = None
        self.dirty = False
        self.outcome: PipelineOutcome | None = None
        self.cancel_event = threading.Event()
        self.study_cancel = threading.Event()
        try:
            self.catalogue = load_catalogue()
        except CodesignError:
            self.catalogue = None

    def compose(self) -> ComposeResult:
        yield Header()
        with TabbedContent(id="tabs"):
            with TabPane("1 Robot", id="robot"):
                yield RobotPanel(id="robot-panel")
            with TabPane("2 Tasks", id="tasks"):
                yield TasksPanel(id="tasks-panel")
            with TabPane("3 Settings", id="settings"):
                yield SettingsPanel(self.catalogue, id="settings-panel")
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
        yield Footer()

    def on_mount(self) -> None:
        self.adopt(self.spec, self.session_path)

    def on_unmount(self) -> None:
        self.stop_work()

    def stop_work(self) -> None:
        """Stop a running solve and study at their next iteration (the app is closing)."""
        self.cancel_event.set()
        self.study_cancel.set()

    # -- the session ---------------------------------------------------------------------

    def adopt(self, spec: SessionSpec, path: Path | None, *, dirty: bool = False) -> None:
        """Make `spec` the session (loaded from `path`, None: not saved) and refresh views."""
        self.spec, self.session_path, self.dirty = spec, path, dirty
        try:
            self.robot = load_session_robot(spec)
        except CodesignError as error:
            self.robot = None
            self.app.push_screen(ErrorDialog.from_error("The robot cannot be loaded", error))
        self.query_one(RobotPanel).show(spec, self.robot)
        self.query_one(TasksPanel).show(spec.tasks, self.robot)
        self.query_one(SettingsPanel).show(spec, self.robot.nv if self.robot else None)
        self.query_one(HistoryPanel).show(self.store_path)
        self.query_one(SelectionPanel).export_folder = path.parent if path else Path.cwd()
        self.query_one(StudiesPanel).export_folder = path.parent if path else Path.cwd()
        self._update_title()

    def edited(self, spec: SessionSpec) -> None:
        """The user changed the session."""
        self.spec, self.dirty = spec, True
        self.query_one(SettingsPanel).spec = spec  # its next edit must start from this spec
        self._update_title()

    @property
    def store_path(self) -> Path | None:
        """Where this session's runs are stored (None until it is saved)."""
        return store_path_for(self.session_path) if self.session_path else None

    def _update_title(self) -> None:
        where = str(self.session_path) if self.session_path else "bundled example, not saved"
        self.title = f"codesign-tui: {self.spec.name}{' *' if self.dirty else ''}"
        self.sub_title = where

    @on(TasksPanel.TasksEdited)
    def _tasks_edited(self, event: TasksPanel.TasksEdited) -> None:
        self.edited(dataclasses.replace(self.spec, tasks=event.tasks))
        self.query_one(TasksPanel).show(event.tasks, self.robot)

    @on(SettingsPanel.SettingsEdited)
    def _settings_edited(self, event: SettingsPanel.SettingsEdited) -> None:
        self.edited(event.spec)
        self.query_one(RobotPanel).show(event.spec, self.robot)

    @on(RobotPanel.PayloadFrameChosen)
    def _payload_frame_chosen(self, event: RobotPanel.PayloadFrameChosen) -> None:
        robot_spec = dataclasses.replace(self.spec.robot, payload_frame=event.frame)
        self.adopt(dataclasses.replace(self.spec, robot=robot_spec), self.session_path, dirty=True)
        self.notify(f"Payload frame: {event.frame}; save to keep it")

    @on(HistoryPanel.SettingsRecalled)
    def _recalled(self, event: HistoryPanel.SettingsRecalled) -> None:
        base = self.session_path.parent if self.session_path else None
        try:
            spec = session_from_text(event.spec_toml, f"run {event.run_id}", base_dir=base)
        except CodesignError as error:
            self.app.push_screen(ErrorDialog.from_error("Cannot use that run's settings", error))
            return
        self.adopt(spec, self.session_path, dirty=True)
        self.notify(f"Loaded the settings of run {event.run_id}; save to keep them")

    # -- open and save -------------------------------------------------------------------

    def action_open(self) -> None:
        """Ask for a session or a URDF and open it."""
        start = self.session_path.parent if self.session_path else Path.cwd()
        self.app.push_screen(
            PathDialog(
                "Open a session (.toml) or a robot (.urdf)",
                (".toml", ".urdf"),
                start,
                must_exist=True,
            ),
            lambda path: self.open_path(path) if path is not None else None,
        )

    def open_path(self, path: Path) -> None:
        """Open a session file, or put a URDF into the current session."""
        try:
            if path.suffix == ".urdf":
                self._open_urdf(path.expanduser().absolute())
            else:
                self.adopt(load_session(path), path.expanduser().absolute())
                self.notify(f"Opened {path}")
        except CodesignError as error:
            self.app.push_screen(ErrorDialog.from_error(f"Cannot open {path.name}", error))

    def _open_urdf(self, path: Path) -> None:
        robot_spec = dataclasses.replace(
            self.spec.robot, urdf=str(path), urdf_path=path, actuator_frames=(), locked_joints=()
        )
        design = self.spec.design
        design = dataclasses.replace(
            design,
            initial_motor_mass=design.initial_motor_mass
            if not isinstance(design.initial_motor_mass, tuple)
            else design.initial_motor_mass[0],
            initial_gear_ratio=design.initial_gear_ratio
            if not isinstance(design.initial_gear_ratio, tuple)
            else design.initial_gear_ratio[0],
        )
        tasks = TasksSpec(listed=(), generate=self.spec.tasks.generate or GeneratedTasks(10))
        spec = dataclasses.replace(self.spec, robot=robot_spec, tasks=tasks, design=design)
        self.adopt(spec, self.session_path, dirty=True)
        if self.robot is not None:
            self.notify(f"Robot {path.name} loaded; listed tasks were dropped (new joints)")

    def action_save(self) -> None:
        """Save to the session's file; a session without one asks for a path."""
        if self.session_path is None:
            self.action_save_as()
        else:
            self.save_to(self.session_path)

    def action_save_as(self) -> None:
        """Ask for a path and save there."""
        start = self.session_path or Path.cwd() / f"{self.spec.name}.toml"
        self.app.push_screen(
            PathDialog("Save session as", (".toml",), start, must_exist=False),
            lambda path: self.save_to(path) if path is not None else None,
        )

    def save_to(self, path: Path) -> None:
        """Write the session atomically to `path` and make it the session's file."""
        path = path.expanduser().absolute()
        try:
            save_session(self.spec, path)
            spec = load_session(path)
        except CodesignError as error:
            self.app.push_screen(ErrorDialog.from_error("Cannot save the session", error))
            return
        self.spec, self.session_path, self.dirty = spec, path, False
        self.query_one(HistoryPanel).show(self.store_path)
        self._update_title()
        self.notify(f"Saved {path}")

    # -- navigation ----------------------------------------------------------------------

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

    @property
    def running(self) -> bool:
        """Whether a run worker is active."""
        return any(w.is_running for w in self.workers if w.group == "run")

    def action_run(self) -> None:
        """Start the pipeline with the stages ticked on the Run tab."""
        self.start_run(self.query_one(RunPanel).skip)

    @on(RunPanel.RunRequested)
    def _run_requested(self, event: RunPanel.RunRequested) -> None:
        self.start_run(event.skip)

    def start_run(self, skip: frozenset[Stage]) -> None:
        """Launch the worker unless a run is going on."""
        if self.running:
            self.notify("A run is already going on; cancel it first (F6)", severity="warning")
            return
        refused = self.query_one(SettingsPanel).refused
        if refused:
            self.notify(
                f"Settings refused {', '.join(refused)}: running with the last valid values",
                severity="warning",
            )
        accepted = self._size_accepted(
            "The run was not started", lambda: check_session_size(self.spec)
        )
        if not accepted:
            return
        self.cancel_event = threading.Event()
        self.query_one(RunPanel).begin(skip, self.spec.name)
        self.action_show_tab("run")
        self.run_worker_thread(self.spec, self.store_path, skip, self.cancel_event)

    def _size_accepted(self, title: str, check: Callable[[], SizeCheck]) -> bool:
        """Run a size check: a refusal opens an error dialog, a large size a warning toast."""
        try:
            size = check()
        except CodesignError as error:
            self.app.push_screen(ErrorDialog.from_error(title, error))
            return False
        if size.warning:
            self.notify(size.warning, severity="warning", timeout=10)
        return True

    @work(thread=True, exclusive=True, exit_on_error=False, group="run")
    def run_worker_thread(
        self,
        spec: SessionSpec,
        store: Path | None,
        skip: frozenset[Stage],
        cancel: threading.Event,
    ) -> PipelineOutcome:
        """Run the pipeline in a thread; results come back as messages."""
        return run_session(
            spec, store_path=store, skip=skip, cancel=cancel.is_set, post=self.post_message
        )

    def action_cancel(self) -> None:
        """Ask the running solve to stop at its next iteration."""
        if not self.running:
            self.notify("Nothing is running")
            return
        self.cancel_event.set()
        self.query_one(RunPanel).note("Cancel requested: stopping at the next iteration...")

    @on(RunPanel.CancelRequested)
    def _cancel_requested(self) -> None:
        self.action_cancel()

    @on(RunIterated)
    def _iterated(self, message: RunIterated) -> None:
        self.query_one(RunPanel).iterated(message.stage, message.log)

    @on(RunStageProgressed)
    def _progressed(self, message: RunStageProgressed) -> None:
        event = message.event
        self.query_one(RunPanel).stage_row(event.stage).advance(
            event.done, event.total, event.message
        )

    @on(RunStageChanged)
    def _stage_changed(self, message: RunStageChanged) -> None:
        panel, event = self.query_one(RunPanel), message.event
        if isinstance(event, StageStarted):
            panel.stage_started(event.stage)
        else:
            panel.stage_row(event.stage).finish(event.status, event.wall_time)

    @on(RunFinished)
    def _finished(self, message: RunFinished) -> None:
        outcome = self.outcome = message.outcome
        self.query_one(RunPanel).set_running(False)
        self.query_one(RunPanel).finished(outcome.status.value)
        self.query_one(ResultsPanel).show(outcome)
        self.query_one(SelectionPanel).show(outcome)
        self.query_one(HistoryPanel).show(self.store_path)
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

    @property
    def studying(self) -> bool:
        """Whether a study worker is active."""
        return any(w.is_running for w in self.workers if w.group == "study")

    @on(StudiesPanel.StudyRequested)
    def _study_requested(self, event: StudiesPanel.StudyRequested) -> None:
        self.start_study(event.kind, event.values)

    def start_study(self, kind: StudyKind, values: tuple[float, ...] | None) -> None:
        """Launch the study worker unless a study is going on."""
        if self.studying:
            self.notify("A study is already going on; cancel it first (c)", severity="warning")
            return
        accepted = self._size_accepted(
            "The study was not started",
            lambda: check_study_size(self.spec, kind, values, workers=1),
        )
        if not accepted:
            return
        panel = self.query_one(StudiesPanel)
        names = self.robot.joint_names if self.robot is not None else ()
        if kind is StudyKind.SINGLE:
            total = None
        else:
            total = len(values) if values is not None else len(DEFAULT_VALUES[kind])
        self.study_cancel = threading.Event()
        panel.begin(kind, names, total)
        self.action_show_tab("studies")
        self.study_worker_thread(self.spec, self.store_path, kind, values, self.study_cancel)

    @work(thread=True, exclusive=True, exit_on_error=False, group="study")
    def study_worker_thread(
        self,
        spec: SessionSpec,
        store_path: Path | None,
        kind: StudyKind,
        values: tuple[float, ...] | None,
        cancel: threading.Event,
    ) -> StudyResult:
        """Run the study in a thread, one point after another (points stream into the store
        when the session is saved; a rerun skips them). Results come back as messages."""

        def point_done(done: int, total: int, point: StudyPoint) -> None:
            self.post_message(StudyPointFinished(done, total, point))

        with open_store(store_path) if store_path is not None else nullcontext() as store:
            result = run_study(
                spec,
                kind,
                values=values,
                store=store,
                workers=1,  # points run in this thread: no process pool inside the UI
                on_point=point_done,
                cancel=cancel.is_set,
            )
        self.post_message(StudyFinished(result))
        return result

    @on(StudiesPanel.CancelRequested)
    def _study_cancel_requested(self) -> None:
        if not self.studying:
            self.notify("No study is running")
            return
        self.study_cancel.set()
        self.query_one(StudiesPanel).note("Cancel requested: stopping after the current point...")

    @on(StudyPointFinished)
    def _study_point(self, message: StudyPointFinished) -> None:
        self.query_one(StudiesPanel).point_finished(message.done, message.total, message.point)

    @on(StudyFinished)
    def _study_finished(self, message: StudyFinished) -> None:
        result = message.result
        self.query_one(StudiesPanel).finished(result)
        self.query_one(HistoryPanel).show(self.store_path)
        self.notify(f"Study {result.kind.value}: {len(result.points)} points")

    @on(Worker.StateChanged)
    def _worker_changed(self, event: Worker.StateChanged) -> None:
        if event.worker.group == "study":
            self._study_worker_changed(event)
            return
        if event.worker.group != "run":
            return
        if event.state is WorkerState.ERROR:
            self.query_one(RunPanel).set_running(False)
            self.query_one(RunPanel).note(f"Run failed: {event.worker.error}")
            error = event.worker.error or RuntimeError("unknown error")
            self.app.push_screen(ErrorDialog.from_error("The run failed", error))
        elif event.state is WorkerState.CANCELLED:
            self.query_one(RunPanel).set_running(False)

    def _study_worker_changed(self, event: Worker.StateChanged) -> None:
        panel = self.query_one(StudiesPanel)
        if event.state is WorkerState.ERROR:
            panel.set_running(False)
            panel.note(f"Study failed: {event.worker.error}")
            error = event.worker.error or RuntimeError("unknown error")
            self.app.push_screen(ErrorDialog.from_error("The study failed", error))
        elif event.state is WorkerState.CANCELLED:
            panel.set_running(False)
