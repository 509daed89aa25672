"""The Textual app: `CodesignApp(session_path).run()` opens the designer on a session."""

from __future__ import annotations

from datetime import datetime
from multiprocessing import resource_tracker
from pathlib import Path
from typing import ClassVar

from textual.app import App
from textual.css.query import NoMatches
from textual.notifications import Notifications, Notify
from textual.screen import ModalScreen
from textual.widgets._toast import ToastRack

from app.commands import DesignerCommands
from app.dialogs.confirm_dialog import ConfirmDialog
from app.dialogs.notifications_dialog import LoggedNotification
from app.leave_question import question_source
from app.preferences import DEFAULT_THEME, save_theme, saved_theme
from app.screens.main_screen import MainScreen
from codesign.errors import CodesignError
from sessions import SessionSpec, default_session, load_session
from sessions.controller import Runner, SessionController
from sessions.runs.child import ChildProcessRunner


class CodesignApp(App[None]):
    """The designer. No path: the bundled example session (saving it asks for a path).

    Args:
        session_path: A session TOML file to open.
        runner: What runs the pipeline and the studies (None: each in a child process,
            `sessions.runs.child.ChildProcessRunner`).
    """

    CSS_PATH = "app.tcss"
    TITLE = "codesign-tui"
    COMMANDS = App.COMMANDS | {DesignerCommands}
    HORIZONTAL_BREAKPOINTS: ClassVar[list[tuple[int, str]]] = [
        (0, "-narrow"),
        (100, "-wide"),
        (150, "-broad"),
    ]
    """Under 100 columns the screens get the class -narrow (app.tcss packs the tab strip); from
    150 -broad (Run: log beside plot; Results: tables beside the plot)."""
    VERTICAL_BREAKPOINTS: ClassVar[list[tuple[int, str]]] = [(0, "-short"), (36, "-tall")]
    """Under 36 rows the screens get the class -short (app.tcss makes controls one line high)."""
    MAX_TOASTS = 2
    """Toasts on screen at once (five covered a dialog's buttons); the rest are in the log."""

    def __init__(self, session_path: Path | None = None, *, runner: Runner | None = None) -> None:
        super().__init__()
        self.runner: Runner = runner if runner is not None else ChildProcessRunner()
        # Textual replaces sys.stderr with an object whose fileno() is -1 while it runs; the
        # engine's process pool would then fail to start multiprocessing's resource tracker
        # ("bad value(s) in fds_to_keep"). Starting the tracker now, while stderr is real,
        # lets the pool's spawned workers reuse it.
        resource_tracker.ensure_running()
        self.session_path = Path(session_path).expanduser().absolute() if session_path else None
        self.startup_error: CodesignError | None = None
        self.notification_log: list[LoggedNotification] = []
        """Every notification, shown as a toast or not (ctrl+n on the designer lists them)."""

    def _initial_session(self) -> tuple[SessionSpec, Path | None]:
        if self.session_path is not None:
            try:
                return load_session(self.session_path), self.session_path
            except CodesignError as error:
                self.startup_error = error
        return default_session(), None

    def on_mount(self) -> None:
        theme = saved_theme()
        self.theme = theme if theme in self.available_themes else DEFAULT_THEME
        self.theme_changed_signal.subscribe(self, lambda chosen: save_theme(chosen.name))
        spec, path = self._initial_session()
        self.push_screen(MainScreen(SessionController(spec, path, runner=self.runner)))
        if self.startup_error is not None:
            from app.dialogs.error_dialog import ErrorDialog

            self.push_screen(
                ErrorDialog.from_error(
                    f"Cannot open {self.session_path}; showing the bundled example instead",
                    self.startup_error,
                )
            )

    def _on_notify(self, event: Notify) -> None:
        """Log every notification; toast it unless a dialog is open, keeping the newest
        `MAX_TOASTS` toasts (Textual's handler, textual pinned in pyproject)."""
        event.prevent_default()  # Textual would also call App._on_notify, adding it anyway
        notification = event.notification
        over_dialog = isinstance(self.screen, ModalScreen)
        self.notification_log.append(
            LoggedNotification(
                datetime.now(), notification.severity, notification.message, not over_dialog
            )
        )
        if over_dialog:
            return
        super()._on_notify(event)
        shown = list(self._notifications)
        for oldest in shown[: max(0, len(shown) - self.MAX_TOASTS)]:
            self._unnotify(oldest)

    def _refresh_notifications(self) -> None:
        """Toasts raised before a dialog opened stay off it (Textual moves the current toasts
        onto each screen pushed); they show again on the screen below once it closes."""
        if not isinstance(self.screen, ModalScreen):
            super()._refresh_notifications()
            return
        try:
            rack = self.screen.get_child_by_type(ToastRack)
        except NoMatches:
            return
        self.call_later(rack.show, Notifications())

    async def action_quit(self) -> None:
        """Ask first when a run or a study goes on or the session has unsaved changes; then
        stop running solves and exit.

        The solves are stopped here because Textual unmounts the screens (whose handler would
        stop them) only late in its shutdown, 2 s after the key press.
        """
        screens = [screen for screen in self.screen_stack if isinstance(screen, MainScreen)]
        lost = [what for screen in screens for what in screen.lost_on_leave()]
        if lost:
            question = question_source(
                "Quit this session",
                lambda: [what for screen in screens for what in screen.lost_on_leave()],
            )
            self.push_screen(
                ConfirmDialog.asking(question, "Quit"),
                lambda quit_: self._quit(screens) if quit_ else None,
            )
            return
        self._quit(screens)

    def _quit(self, screens: list[MainScreen]) -> None:
        for screen in screens:
            screen.stop_work()
        self.exit()
