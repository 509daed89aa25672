"""Which run the Results and Selection views show: the run this screen ran, a stored run
reopened from History, or (after opening a session) that session's latest stored run."""

from __future__ import annotations

from textual import on
from textual.widgets import TabbedContent

from app.screens.editing_screen import EditingScreen
from app.widgets.history_panel import HistoryPanel
from app.widgets.results_panel import ResultsPanel
from app.widgets.selection_panel import SelectionPanel
from app.widgets.stored_run_view import LatestRunRequested
from app.widgets.studies_panel import StudiesPanel
from codesign.errors import CodesignError
from sessions.runs.pipeline import PipelineOutcome
from sessions.runs.stored_view import load_stored_view, runs_after


class ShownRunScreen(EditingScreen):
    """The session's edits (`EditingScreen`) and the run its result views show."""

    outcome: PipelineOutcome | None = None
    """The latest run this screen ran on the session (None: none since it was opened)."""

    def session_opened(self) -> None:
        """Another session was opened: its own latest stored run replaces the results."""
        self.outcome = None
        self.show_latest_run()
        if not self.controller.studying:
            self.query_one(StudiesPanel).clear()

    # -- the runs shown ------------------------------------------------------------------

    def show_latest_run(self) -> None:
        """Results and Selection show the latest run: the one this screen ran, else the
        session's latest finished stored run (naming the unfinished ones after it), else its
        latest stored run, else nothing."""
        if self.outcome is not None:
            self.query_one(ResultsPanel).show(self.outcome)
            self.query_one(SelectionPanel).show(self.outcome)
            return
        view = None
        store = self.controller.store_path
        if store is not None:
            try:
                view = load_stored_view(store)
            except CodesignError as error:
                self.notify(f"Cannot read the stored runs: {error.message}", severity="error")
        if view is None:
            self.query_one(ResultsPanel).show(None)
            self.query_one(SelectionPanel).show(None)
            return
        self.query_one(ResultsPanel).show_stored(view)
        self.query_one(SelectionPanel).show_stored(view)
        later = runs_after(store, view.run_id) if store is not None else ()
        if later:
            newer = ", ".join(f"run {run_id} ({status})" for run_id, status in later)
            self.notify(
                f"Showing run {view.run_id}, the latest finished; {newer} after it: "
                "7 History, Enter to reopen",
                timeout=10,
            )

    @on(LatestRunRequested)
    def _latest_requested(self, event: LatestRunRequested) -> None:
        event.stop()
        self.show_latest_run()
        self.notify("Showing the latest run")

    @on(HistoryPanel.RunReopened)
    def _run_reopened(self, event: HistoryPanel.RunReopened) -> None:
        store = self.controller.store_path
        if store is None:
            return
        try:
            view = load_stored_view(store, event.run_id)
        except CodesignError as error:
            self._show_error(f"Cannot reopen run {event.run_id}", error)
            return
        if view is None:
            return
        self.query_one(ResultsPanel).show_stored(view)
        self.query_one(SelectionPanel).show_stored(view)
        self.action_show_tab("results")
        self.notify(f"Run {event.run_id} shown in Results and Selection; l: the latest run")

    def action_show_tab(self, tab: str) -> None:
        """Switch to one of the views."""
        self.query_one(TabbedContent).active = tab
