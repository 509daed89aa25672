"""Past runs from the session's result store: what each was started with, one run's stored
results, and two runs side by side (`sessions.runs.run_records` reads them)."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical, VerticalScroll
from textual.message import Message
from textual.widgets import DataTable, Label, Static

from app.dialogs.confirm_dialog import ConfirmDialog
from app.dialogs.note_dialog import NoteDialog
from app.formatting import number
from codesign.errors import CodesignError
from sessions import RunStatus, StoredRun, open_store
from sessions.runs.run_records import (
    ComparedRow,
    against,
    compare_runs,
    run_results,
    run_settings,
    study_mark,
)
from sessions.store_records import RunInfo


def _cell(value: int | None) -> str:
    return "?" if value is None else str(value)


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
        Binding(
            "m",
            "mark",
            "Mark to compare",
            id="history.mark",
            tooltip="Mark the highlighted run to compare another one with",
        ),
        Binding(
            "c",
            "compare",
            "Compare with marked",
            id="history.compare",
            tooltip="Show the highlighted run beside the marked one",
        ),
        Binding(
            "a",
            "annotate",
            "Name/note",
            id="history.annotate",
            tooltip="Name or annotate the highlighted run (its Note)",
        ),
        Binding(
            "d,delete",
            "delete",
            "Delete run",
            id="history.delete",
            tooltip="Delete the highlighted run from the store (asks first)",
        ),
    ]

    @dataclass
    class RunReopened(Message):
        """The user wants a stored run's results in the Results and Selection views."""

        run_id: int

    @dataclass
    class SettingsRecalled(Message):
        """The user wants the session text a past run was started with."""

        spec_toml: str
        run_id: int

    def __init__(self, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.store_path: Path | None = None
        self.opened: StoredRun | None = None
        self.marked: int | None = None
        """The run marked to compare with (m)."""
        self.compared: tuple[ComparedRow, ...] = ()

    def compose(self) -> ComposeResult:
        yield Static(NO_STORE, id="history-status", markup=False)
        table: DataTable[str] = DataTable(id="history-runs", cursor_type="row", zebra_stripes=True)
        table.add_columns("Run", "Started (UTC)", "Status", "Robot", "N_t", "N_p", "w_t", "Note")
        yield table
        with VerticalScroll(id="history-detail"):
            yield Label(
                "Select a run and press Enter to show it in Results and Selection.",
                id="history-detail-title",
                classes="section-title",
            )
            stages: DataTable[str] = DataTable(id="history-stages", cursor_type="row")
            stages.add_columns(
                "Stage", "Status", "Wall, s", "Iterations", "Energy, J", "Duration, s", "Cost"
            )
            yield stages
            yield Static("", id="history-summary", markup=False)
            compare: DataTable[str] = DataTable(id="history-compare", cursor_type="row")
            compare.add_columns("Quantity", "Run", "Run", "Change")
            yield compare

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
                runs, texts = store.list_runs(), store.session_texts()
                studies = {
                    run.run_id: study_mark(store.load_run(run.run_id, arrays=False)) for run in runs
                }
        except CodesignError as error:
            status.update(f"Cannot read {store_path}: {error.message}")
            return
        status.update(
            f"{len(runs)} run{'' if len(runs) == 1 else 's'} in {store_path}  "
            "(Enter: show it in Results, m: mark, c: compare with the marked run, a: name/note, "
            "d: delete)"
        )
        # The year only for runs of another year: the table then fits 80 columns with a note.
        this_year = {datetime.now(UTC).year}
        other_years = {run.started_at.year for run in runs} - this_year
        stamp = "%Y-%m-%d %H:%M:%S" if other_years else "%m-%d %H:%M:%S"
        for run in reversed(runs):
            settings = run_settings(texts.get(run.run_id, ""), store_path.parent)
            marked = " (marked)" if run.run_id == self.marked else ""
            study = studies.get(run.run_id)
            varied = study.varies if study is not None else ""
            table.add_row(
                f"{run.run_id}{marked}",
                run.started_at.strftime(stamp),
                run.status.value,
                settings.robot,
                "varied" if varied == "N_t" else _cell(settings.tasks),
                "varied" if varied == "N_p" else _cell(settings.points),
                "varied" if varied == "w_t" else number(settings.w_t),
                "; ".join(part for part in (str(study or ""), run.note) if part),
                key=str(run.run_id),
            )

    def action_refresh(self) -> None:
        """Re-read the store."""
        self.show(self.store_path)

    @on(DataTable.RowSelected, "#history-runs")
    def _opened(self, event: DataTable.RowSelected) -> None:
        event.stop()
        if event.row_key.value is not None:
            run_id = int(event.row_key.value)
            self.open_run(run_id)
            self.post_message(self.RunReopened(run_id))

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
        self._show_part("stages")
        settings = run_settings(run.spec_toml, self.store_path.parent)
        self.query_one("#history-detail-title", Label).update(
            f"Run {run_id}: {run.info.status.value}, {settings.robot}, N_t "
            f"{_cell(settings.tasks)}, N_p {_cell(settings.points)}, w_t "
            f"{number(settings.w_t)}  (o: use its settings)"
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

    def _summary_text(self, run: StoredRun) -> str:
        """The run's stored results: the design, Table I and the co-design's tasks."""
        results = run_results(run, self.store_path.parent if self.store_path else None)
        lines = [f"Co-design: {results.codesign_status or 'did not finish'}"]
        lines += [
            f"  {joint}: motor {number(mass, 3)} kg, ratio {number(ratio, 3)}"
            for joint, mass, ratio in results.design
        ]
        if results.cases:
            lines.append("Table I (means):")
        lines += [
            f"  {title}: energy {number(energy)} J, duration {number(duration)} s, cost "
            f"{number(cost)}"
            for title, energy, duration, cost in results.cases
        ]
        if results.tasks:
            lines.append("Tasks of the co-design:")
        lines += [
            f"  {name}: energy {number(energy)} J, duration {number(duration)} s, cost "
            f"{number(cost)}"
            for name, energy, duration, cost in results.tasks
        ]
        logged = {stage: len(rows) for stage, rows in run.iterations.items()}
        if logged:
            lines.append("Iterations logged: " + ", ".join(f"{k} {v}" for k, v in logged.items()))
        if run.files:
            lines.append("Files: " + ", ".join(run.files))
        return "\n".join(lines)

    def _highlighted(self) -> int | None:
        table = self.query_one("#history-runs", DataTable)
        if table.row_count == 0:
            return None
        key = table.coordinate_to_cell_key(table.cursor_coordinate).row_key.value
        return int(key) if key is not None else None

    def action_mark(self) -> None:
        """Mark the highlighted run; `c` on another shows the two side by side."""
        run_id = self._highlighted()
        if run_id is None:
            self.notify("No run to mark", severity="warning")
            return
        self.marked = run_id
        row = self.query_one("#history-runs", DataTable).cursor_row
        self.show(self.store_path)
        self.query_one("#history-runs", DataTable).move_cursor(row=row)
        self.notify(f"Run {run_id} marked: highlight another and press c to compare")

    def action_compare(self) -> None:
        """Show the highlighted run beside the marked one."""
        second = self._highlighted()
        if self.marked is None or second is None or self.store_path is None:
            self.notify("Mark a run first (m), then highlight another", severity="warning")
            return
        try:
            with open_store(self.store_path) as store:
                runs = [store.load_run(i, arrays=False) for i in (self.marked, second)]
        except CodesignError as error:
            self.notify(error.message, severity="error")
            return
        base = self.store_path.parent
        self.compared = compare_runs(against(runs[0], runs[1], base), run_results(runs[1], base))
        table = self.query_one("#history-compare", DataTable)
        self._show_part("compare")
        table.clear(columns=True)
        values = ([row.first for row in self.compared], [row.second for row in self.compared])
        labels = (f"Run {self.marked}", f"Run {second}")
        widths = [
            max(map(len, (label, *column))) for label, column in zip(labels, values, strict=True)
        ]
        change = max(map(len, ("Change", *(row.change for row in self.compared))))
        # Quantity gives way first (cropped), so Change stays in view at 80 columns
        room = self.size.width - sum(widths) - change - 2 * 4 - 2
        longest = max(map(len, ("Quantity", *(row.quantity for row in self.compared))))
        table.add_column("Quantity", width=max(min(longest, room), 16))
        for label, width in zip(labels, widths, strict=True):
            table.add_column(label, width=width)
        table.add_column("Change", width=change)
        for row in self.compared:
            table.add_row(row.quantity, row.first, row.second, row.change)
        self.query_one("#history-detail-title", Label).update(
            f"Run {self.marked} (marked) against run {second}"
        )

    def _run_info(self, run_id: int) -> RunInfo | None:
        if self.store_path is None:
            return None
        try:
            with open_store(self.store_path) as store:
                return next((run for run in store.list_runs() if run.run_id == run_id), None)
        except CodesignError as error:
            self.notify(error.message, severity="error")
            return None

    def _keep_cursor(self) -> None:
        """Re-read the store, the cursor on the same row (or the last)."""
        table = self.query_one("#history-runs", DataTable)
        row = table.cursor_row
        self.show(self.store_path)
        if table.row_count:
            table.move_cursor(row=min(row, table.row_count - 1))

    def action_annotate(self) -> None:
        """Ask for the highlighted run's name or note and store it."""
        run_id = self._highlighted()
        info = self._run_info(run_id) if run_id is not None else None
        if run_id is None or info is None:
            self.notify("No run to name or annotate", severity="warning")
            return

        def noted(note: str | None) -> None:
            if note is None or self.store_path is None:
                return
            try:
                with open_store(self.store_path) as store:
                    store.set_note(run_id, note)
            except CodesignError as error:
                self.notify(error.message, severity="error")
                return
            self._keep_cursor()
            self.notify(f"Run {run_id}: note {'set' if note else 'cleared'}")

        self.app.push_screen(NoteDialog(run_id, info.note), noted)

    def action_delete(self) -> None:
        """Delete the highlighted run from the store, after asking (not one still running)."""
        run_id = self._highlighted()
        info = self._run_info(run_id) if run_id is not None else None
        if run_id is None or info is None:
            self.notify("No run to delete", severity="warning")
            return
        if info.status is RunStatus.RUNNING:
            self.notify(f"Run {run_id} is still running: cancel it first (F6)", severity="warning")
            return

        def answered(delete: bool | None) -> None:
            if not delete or self.store_path is None:
                return
            try:
                with open_store(self.store_path) as store:
                    store.delete_run(run_id)
            except CodesignError as error:
                self.notify(error.message, severity="error")
                return
            if self.marked == run_id:
                self.marked = None
            if self.opened is not None and self.opened.info.run_id == run_id:
                self.opened = None
            self._keep_cursor()
            self.notify(f"Run {run_id} deleted")

        note = f" ({info.note})" if info.note else ""
        self.app.push_screen(
            ConfirmDialog(
                "Delete run?",
                f"Run {run_id}{note}, {info.status.value}, started "
                f"{info.started_at:%Y-%m-%d %H:%M:%S}: its results, iterations and files are "
                "removed from the store for good.",
                "Delete",
            ),
            answered,
        )

    def _show_part(self, shown: str) -> None:
        """The detail shows one run's stages and summary, or the comparison at full height."""
        comparing = shown == "compare"
        self.query_one("#history-stages").display = not comparing
        self.query_one("#history-summary").display = not comparing
        self.query_one("#history-compare").display = comparing

    def action_recall(self) -> None:
        """Ask the screen to load the opened run's session settings."""
        if self.opened is None:
            self.notify("Open a run first (Enter on a row)", severity="warning")
            return
        self.post_message(self.SettingsRecalled(self.opened.spec_toml, self.opened.info.run_id))
