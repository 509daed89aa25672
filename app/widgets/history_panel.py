"""Past runs from the session's result store, and the stored summaries of one of them."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical, VerticalScroll
from textual.message import Message
from textual.widgets import DataTable, Label, Static

from app.formatting import number
from codesign.errors import CodesignError
from codesign.studies.compare import CASE_TITLES, Case
from sessions import StoredRun, open_store

NO_STORE = (
    "This session has no file yet, so its runs are not stored. Save it (Ctrl+S): the run "
    "history then lives next to the session file."
)


class HistoryPanel(Vertical):
    """Lists the runs of the store; Enter shows one run's summaries."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding(
            "o",
            "recall",
            "Use its settings",
            id="history.recall",
            tooltip="Load the session settings the highlighted run was started with",
        ),
        Binding("f", "refresh", "Refresh", id="history.refresh", tooltip="Re-read the store"),
    ]

    @dataclass
    class SettingsRecalled(Message):
        """The user wants the session text a past run was started with."""

        spec_toml: str
        run_id: int

    def __init__(self, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.store_path: Path | None = None
        self.opened: StoredRun | None = None

    def compose(self) -> ComposeResult:
        yield Static(NO_STORE, id="history-status", markup=False)
        table: DataTable[str] = DataTable(id="history-runs", cursor_type="row", zebra_stripes=True)
        table.add_columns("Run", "Started (UTC)", "Status", "Session", "Note")
        yield table
        with VerticalScroll(id="history-detail"):
            yield Label(
                "Select a run and press Enter to see its stored summaries.",
                id="history-detail-title",
                classes="section-title",
            )
            stages: DataTable[str] = DataTable(id="history-stages", cursor_type="row")
            stages.add_columns(
                "Stage", "Status", "Wall, s", "Iterations", "Energy, J", "Duration, s", "Cost"
            )
            yield stages
            yield Static("", id="history-summary", markup=False)

    def show(self, store_path: Path | None) -> None:
        """List the runs in `store_path` (None: the session is not saved)."""
        self.store_path = store_path
        table = self.query_one("#history-runs", DataTable)
        table.clear()
        status = self.query_one("#history-status", Static)
        if store_path is None:
            status.update(NO_STORE)
            return
        if not store_path.exists():
            status.update(f"No runs yet ({store_path.name} is created by the first run).")
            return
        try:
            with open_store(store_path) as store:
                runs = store.list_runs()
        except CodesignError as error:
            status.update(f"Cannot read {store_path}: {error.message}")
            return
        status.update(f"{len(runs)} run{'' if len(runs) == 1 else 's'} in {store_path}")
        for run in reversed(runs):
            table.add_row(
                str(run.run_id),
                run.started_at.strftime("%Y-%m-%d %H:%M:%S"),
                run.status.value,
                run.session_name,
                run.note,
                key=str(run.run_id),
            )

    def action_refresh(self) -> None:
        """Re-read the store."""
        self.show(self.store_path)

    @on(DataTable.RowSelected, "#history-runs")
    def _opened(self, event: DataTable.RowSelected) -> None:
        event.stop()
        if event.row_key.value is not None:
            self.open_run(int(event.row_key.value))

    def open_run(self, run_id: int) -> None:
        """Load one run (without its arrays) and show its stage summaries."""
        if self.store_path is None:
            return
        try:
            with open_store(self.store_path) as store:
                self.opened = store.load_run(run_id, arrays=False)
        except CodesignError as error:
            self.notify(error.message, severity="error")
            return
        run = self.opened
        self.query_one("#history-detail-title", Label).update(
            f"Run {run_id}: {run.info.status.value}, session '{run.info.session_name}'  "
            f"(o: use its settings)"
        )
        stages = self.query_one("#history-stages", DataTable)
        stages.clear()
        for stage in run.stages:
            summary = stage.summary
            stages.add_row(
                stage.name,
                stage.status,
                f"{stage.wall_s:.1f}",
                str(stage.iterations),
                number(summary.get("mean_energy_J")),
                number(summary.get("mean_duration_s")),
                number(summary.get("mean_cost")),
            )
        self.query_one("#history-summary", Static).update(self._summary_text(run))

    @staticmethod
    def _summary_text(run: StoredRun) -> str:
        lines: list[str] = []
        stored = {stage.name: stage.summary for stage in run.stages}
        for row in stored.get("codesign", {}).get("design", []):
            lines.append(
                f"{row['joint']}: motor {row['motor_mass_kg']:.3g} kg, "
                f"ratio {row['gear_ratio']:.3g}"
            )
        cases: dict[str, Any] = stored.get("compare", {}).get("cases", {})
        for key, case in cases.items():
            title = CASE_TITLES.get(Case(key), key) if key in Case._value2member_map_ else key
            lines.append(
                f"{title}: energy {number(case['energy_J'])} J, duration "
                f"{number(case['duration_s'])} s, cost {number(case['cost'])}"
            )
        logged = {stage: len(rows) for stage, rows in run.iterations.items()}
        if logged:
            lines.append("Iterations logged: " + ", ".join(f"{k} {v}" for k, v in logged.items()))
        if run.files:
            lines.append("Files: " + ", ".join(run.files))
        return "\n".join(lines)

    def action_recall(self) -> None:
        """Ask the screen to load the opened run's session settings."""
        if self.opened is None:
            self.notify("Open a run first (Enter on a row)", severity="warning")
            return
        self.post_message(self.SettingsRecalled(self.opened.spec_toml, self.opened.info.run_id))
