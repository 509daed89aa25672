"""The studies view: sweep w_t, N_t or N_p (or co-design each task alone), watch the points
arrive, plot metrics and design against the varied value, export the points as CSV."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, VerticalScroll
from textual.message import Message
from textual.widgets import Button, DataTable, Input, Label, Select, Static

from app.dialogs.error_dialog import ErrorDialog
from app.dialogs.path_dialog import PathDialog
from app.formatting import counted, number
from app.messages import StudyPointFinished
from app.widgets.study_plot import StudyChart
from codesign.files import write_text_atomically
from sessions.errors import SessionError
from sessions.runs.family_study import FAMILY_GROUPS
from sessions.runs.studies import DEFAULT_VALUES, StudyKind, StudyPoint, StudyResult, study_csv

KIND_TITLES = {
    StudyKind.W_T: "w_t: task-time weight",
    StudyKind.N_T: "N_t: number of tasks",
    StudyKind.N_P: "N_p: points per trajectory",
    StudyKind.SINGLE: "single: each task alone",
    StudyKind.FAMILIES: "families: one co-design per motor family group",
}
VALUE_NAMES = {StudyKind.W_T: "w_t", StudyKind.N_T: "N_t", StudyKind.N_P: "N_p"}


def parse_values(kind: StudyKind, text: str) -> tuple[float, ...] | None:
    """The comma-separated values typed for `kind` (None: the defaults).

    Raises:
        SessionError: A value is not a number, or not a positive one.
    """
    if kind in (StudyKind.SINGLE, StudyKind.FAMILIES) or not text.strip():
        return None
    values: list[float] = []
    for piece in text.replace(";", ",").split(","):
        piece = piece.strip()
        if not piece:
            continue
        try:
            value = float(piece)
        except ValueError:
            raise SessionError(
                f"study values: {piece!r} is not a number",
                hint="type numbers separated by commas, e.g. 1, 10, 100; empty = the defaults",
            ) from None
        if not math.isfinite(value) or value <= 0:
            raise SessionError(f"study values: {piece} must be positive", hint="e.g. 1, 10, 100")
        if kind is not StudyKind.W_T and value != int(value):
            raise SessionError(
                f"study values: {VALUE_NAMES[kind]} = {piece} must be a whole number",
                hint="e.g. 1, 5, 10",
            )
        values.append(value)
    return tuple(values) or None


def _defaults_text(kind: StudyKind) -> str:
    if kind is StudyKind.SINGLE:
        return "one co-design per task of the session (no values)"
    if kind is StudyKind.FAMILIES:
        return "one co-design per family group: " + ", ".join(FAMILY_GROUPS)
    return "defaults: " + ", ".join(f"{value:.3g}" for value in DEFAULT_VALUES[kind])


NO_STUDY = "No study yet: pick a kind, optionally type values (comma-separated), press Run (r)."


class StudiesPanel(VerticalScroll):
    """Shows a study as it runs (the study worker posts its points here); posts
    `StudyRequested` and `CancelRequested` to the screen."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding(
            "r",
            "start_study",
            "Run study",
            id="studies.run",
            tooltip="Run the chosen study in the background",
        ),
        Binding(
            "c",
            "cancel_study",
            "Cancel study",
            id="studies.cancel",
            tooltip="Stop the study now (the point in progress is dropped)",
        ),
        Binding(
            "e",
            "export",
            "Export CSV",
            id="studies.export",
            tooltip="Write the study's points to a CSV file",
        ),
    ]

    @dataclass
    class StudyRequested(Message):
        """The user asked to run a study of `kind` (values None: the defaults)."""

        kind: StudyKind
        values: tuple[float, ...] | None

    class CancelRequested(Message):
        """The user asked to stop the running study."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.kind = StudyKind.W_T
        self.joint_names: tuple[str, ...] = ()
        self.points: list[StudyPoint] = []
        self.result: StudyResult | None = None
        self.export_folder = Path.cwd()
        self._typed: dict[StudyKind, str] = {}
        """The values typed for each kind (a kind's values mean nothing for another)."""
        self._shown_kind = StudyKind.W_T

    def compose(self) -> ComposeResult:
        with Horizontal(id="studies-controls"):
            yield Select(
                [(title, kind.value) for kind, title in KIND_TITLES.items()],
                value=StudyKind.W_T.value,
                allow_blank=False,
                id="studies-kind",
            )
            yield Input(placeholder=_defaults_text(StudyKind.W_T), id="studies-values")
            yield Button("Run", variant="success", id="studies-run")
            yield Button("Cancel", variant="error", id="studies-cancel", disabled=True)
            yield Button("Export", id="studies-export", disabled=True)
        yield Static(
            NO_STUDY,
            id="studies-progress",
            markup=False,
        )
        table: DataTable[str] = DataTable(id="studies-table", cursor_type="row", zebra_stripes=True)
        table.add_columns(
            "Value", "Status", "Iter.", "Wall, s", "Energy, J", "Duration, s", "Cost", "Design"
        )
        yield table
        yield Label(
            "Design against the varied value: motor mass and gear ratio, one line per joint",
            classes="section-title",
        )
        with Horizontal(id="studies-plots"):
            yield StudyChart("studies-plot-metrics")
            yield StudyChart("studies-plot-design")

    @property
    def values_text(self) -> str:
        """What is typed in the values field."""
        return self.query_one("#studies-values", Input).value

    @on(Select.Changed, "#studies-kind")
    def _kind_changed(self, event: Select.Changed) -> None:
        event.stop()
        kind = StudyKind(str(event.value))
        field = self.query_one("#studies-values", Input)
        self._typed[self._shown_kind] = field.value
        self._shown_kind = kind
        field.value = self._typed.get(kind, "")
        field.placeholder = _defaults_text(kind)
        field.disabled = kind in (StudyKind.SINGLE, StudyKind.FAMILIES)

    @on(Input.Submitted, "#studies-values")
    def _values_submitted(self, event: Input.Submitted) -> None:
        """Enter in the values field runs the study (or says what is wrong with them)."""
        event.stop()
        self.action_start_study()

    @property
    def chosen_kind(self) -> StudyKind:
        """The kind picked in the selector."""
        return StudyKind(str(self.query_one("#studies-kind", Select).value))

    def action_start_study(self) -> None:
        """Ask the screen to run the chosen study with the typed values."""
        kind = self.chosen_kind
        try:
            values = parse_values(kind, self.values_text)
        except SessionError as error:
            self.app.push_screen(ErrorDialog.from_error("Cannot run the study", error))
            return
        self.post_message(self.StudyRequested(kind, values))

    def action_cancel_study(self) -> None:
        """Ask the screen to stop the study."""
        self.post_message(self.CancelRequested())

    # -- fed by the screen ---------------------------------------------------------------

    def set_running(self, running: bool) -> None:
        """Enable Run or Cancel (and Export when there are points)."""
        self.query_one("#studies-run", Button).disabled = running
        self.query_one("#studies-cancel", Button).disabled = not running
        self.query_one("#studies-export", Button).disabled = running or self.result is None

    def clear(self) -> None:
        """Another session was opened: its studies are not this one's (drop the shown one)."""
        self.points, self.result = [], None
        self.query_one("#studies-table", DataTable).clear()
        self._progress(NO_STUDY)
        self._draw()
        self.set_running(False)

    def begin(self, kind: StudyKind, joint_names: tuple[str, ...], total: int | None) -> None:
        """A study of `kind` started: clear the previous one."""
        self.kind, self.joint_names, self.points, self.result = kind, joint_names, [], None
        self.query_one("#studies-table", DataTable).clear()
        count = counted(total, "point") if total is not None else "points"
        self._progress(f"Study {kind.value}: started, {count} to go...")
        self._draw()
        self.set_running(True)

    def point_finished(self, done: int, total: int, point: StudyPoint) -> None:
        """A point arrived: add its row, redraw, say how far the study is."""
        self.points.append(point)
        self._add_row(point)
        self._progress(
            f"Study {self.kind.value}: {done}/{counted(total, 'point')}; last "
            f"{self._value_text(point)} "
            f"{point.status} in {point.wall_time:.1f} s, cost {number(point.mean_cost)}"
        )
        self._draw()

    @on(StudyPointFinished)
    def _point_arrived(self, message: StudyPointFinished) -> None:
        message.stop()
        self.point_finished(message.done, message.total, message.point)

    def finished(self, result: StudyResult) -> None:
        """The study returned (finished or cancelled): show every point, reused ones too."""
        self.result, self.kind = result, result.kind
        self.joint_names, self.points = result.joint_names, list(result.points)
        table = self.query_one("#studies-table", DataTable)
        table.clear()
        for point in result.points:
            self._add_row(point)
        reused = sum(point.reused for point in result.points)
        where = f"run {result.run_id}" if result.run_id is not None else "not stored"
        self._progress(
            f"Study {result.kind.value}: {counted(len(result.points), 'point')} ({reused} reused "
            "from the "
            f"store), {where}.  e: export CSV"
        )
        self._draw()
        self.set_running(False)

    def note(self, text: str) -> None:
        """Replace the progress line."""
        self._progress(text)

    def _progress(self, text: str) -> None:
        self.query_one("#studies-progress", Static).update(text)

    def _value_text(self, point: StudyPoint) -> str:
        if self.kind is StudyKind.SINGLE:
            return f"task {int(point.value) + 1}"
        if point.label:
            return point.label
        return f"{VALUE_NAMES[self.kind]}={point.value:.4g}"

    def _add_row(self, point: StudyPoint) -> None:
        design = "  ".join(
            f"{m:.3g}/{n:.3g}" for m, n in zip(point.motor_mass, point.gear_ratio, strict=False)
        )
        value = (
            f"task {int(point.value) + 1}"
            if self.kind is StudyKind.SINGLE
            else f"{point.value:.4g}"
        )
        self.query_one("#studies-table", DataTable).add_row(
            value + (" (reused)" if point.reused else ""),
            point.status,
            str(point.iterations),
            f"{point.wall_time:.1f}",
            number(point.mean_energy),
            number(point.mean_duration),
            number(point.mean_cost),
            design or "-",
        )

    def _draw(self) -> None:
        charts = {chart.plot_id: chart for chart in self.query(StudyChart)}
        charts["studies-plot-metrics"].show_metrics(self.kind, self.points)
        charts["studies-plot-design"].show_design(self.kind, self.points, self.joint_names)

    # -- export --------------------------------------------------------------------------

    def action_export(self) -> None:
        """Ask for a CSV path and write the study there."""
        if self.result is None:
            self.notify("No finished study to export yet", severity="warning")
            return
        start = self.export_folder / f"study_{self.result.kind.value}.csv"
        self.app.push_screen(
            PathDialog("Export study as CSV", (".csv",), start, must_exist=False),
            lambda path: self.export_to(path) if path is not None else None,
        )

    def export_to(self, path: Path) -> None:
        """Write `study_csv` of the finished study to `path` (atomically)."""
        if self.result is None:
            return
        path = path.expanduser().absolute()
        try:
            write_text_atomically(path, study_csv(self.result))
        except OSError as error:
            self.app.push_screen(ErrorDialog.from_error("Study export failed", error))
            return
        self.export_folder = path.parent
        self.notify(f"Study written to {path}")

    @on(Button.Pressed, "#studies-run")
    def _run_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        self.action_start_study()

    @on(Button.Pressed, "#studies-cancel")
    def _cancel_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        self.action_cancel_study()

    @on(Button.Pressed, "#studies-export")
    def _export_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        self.action_export()
