"""Ranked catalogue combinations as master and detail: a table of every rank (total cost, its
difference to rank 1, the pairs re-optimised under their ratings, the parts per joint, condensed
to what differs from rank 1 when one column per joint would not fit) and, for the highlighted
rank, its comparison with the optimum, its parts, its margins (the tightest marked) and the
rejections grouped; export a BOM of the highlighted rank."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any, ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import VerticalScroll
from textual.css.scalar import Unit
from textual.widgets import DataTable, Label, Static

from app.dialogs.confirm_dialog import ConfirmDialog
from app.dialogs.error_dialog import ErrorDialog
from app.dialogs.path_dialog import PathDialog
from app.dialogs.rank_dialog import RankDialog
from app.formatting import number, percent_change
from app.widgets.candidate_detail import candidate_detail, rejections_detail
from app.widgets.margins_view import MarginsView
from app.widgets.ranking_table import parts_legend, ranking_table
from app.widgets.stored_run_view import (
    LatestRunRequested,
    active_limits_line,
    banner_text,
    reason_kind,
    selection_text,
)
from codesign.files import write_text_atomically
from sessions.runs.exports import bom_with_metadata
from sessions.runs.pipeline import PipelineOutcome, Stage, StageStatus
from sessions.runs.stored_view import StoredRunView

NOT_RUN = "Selection has not run: tick 'Selection' on the Run tab and run the session."


def _reason_kind(rejection: Any) -> str:
    """What kind of check rejected a pair ("peak joint torque", ...), without joint or numbers."""
    return reason_kind(str(getattr(rejection, "reason", rejection)))


class SelectionPanel(VerticalScroll):
    """Shows one ranked candidate at a time (`show` is called by the screen after a run)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("n", "step(1)", "Next", id="selection.next", tooltip="Next ranked combination"),
        Binding(
            "p",
            "step(-1)",
            "Previous",
            id="selection.previous",
            tooltip="Previous ranked combination",
        ),
        Binding("j", "jump", "Jump", id="selection.jump", tooltip="Jump to a rank"),
        Binding(
            "b",
            "export",
            "Export BOM",
            id="selection.export",
            tooltip="Write the shown combination's bill of materials as CSV",
        ),
        Binding(
            "l",
            "latest",
            "Latest run",
            id="selection.latest",
            tooltip="Show the latest run again (after reopening a stored run from History)",
        ),
    ]

    def __init__(self, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.outcome: PipelineOutcome | None = None
        self.candidates: tuple[Any, ...] = ()
        self.rejections: tuple[Any, ...] = ()
        self.index = 0
        self.export_folder = Path.cwd()
        self._ranking_room = 0
        """The width the ranking was laid out for (a resize past it lays it out again)."""

    def compose(self) -> ComposeResult:
        yield Static("", id="selection-banner", classes="stored-banner", markup=False)
        yield Static(NOT_RUN, id="selection-status", markup=False)
        ranking: DataTable[str] = DataTable(
            id="selection-ranking", cursor_type="row", zebra_stripes=True
        )
        ranking.add_class("candidate-only")
        yield ranking
        yield Static("", id="selection-ranking-legend", markup=False)
        yield Static(
            "", id="selection-detail-title", classes="section-title candidate-only", markup=False
        )
        yield Label("Against the continuous optimum", classes="section-title candidate-only")
        compare = self._table("selection-compare", "", "Selected", "Continuous", "Change")
        compare.add_class("candidate-only")
        yield compare
        yield Label("Parts per joint", classes="section-title candidate-only")
        yield Static("", id="selection-parts", classes="candidate-only")
        yield Label("Rejected combinations", classes="section-title selection-ran")
        yield Static("", id="selection-rejections", classes="selection-ran")
        yield MarginsView(id="selection-margins")

    @staticmethod
    def _table(table_id: str, *columns: str) -> DataTable[str]:
        table: DataTable[str] = DataTable(id=table_id, cursor_type="row", zebra_stripes=True)
        table.add_columns(*columns)
        return table

    def show(self, outcome: PipelineOutcome | None) -> None:
        """Take the ranking of `outcome` (absent: say selection has not run)."""
        self.outcome = outcome
        self.query_one("#selection-banner", Static).display = False
        selection = getattr(outcome, "selection", None) if outcome else None
        self.candidates = tuple(getattr(selection, "candidates", ()) or ())
        self.rejections = tuple(getattr(selection, "rejections", ()) or ())
        self.index = 0
        self._fill_ranking()
        self._draw()

    def show_stored(self, view: StoredRunView) -> None:
        """Show the ranking a stored run kept (reopened from History), under a banner."""
        self.show(None)
        banner = self.query_one("#selection-banner", Static)
        banner.update(banner_text(view))
        banner.display = True
        self.query_one("#selection-status", Static).update(selection_text(view))
        for widget in self.query(".selection-ran"):
            widget.display = False

    def action_latest(self) -> None:
        """Ask the screen for the latest run."""
        self.post_message(LatestRunRequested())

    @property
    def shown(self) -> Any | None:
        """The candidate on screen."""
        return self.candidates[self.index] if self.candidates else None

    def _empty_status(self) -> str:
        """Why there is no candidate to show: not run, or run and nothing was feasible."""
        report = None
        if self.outcome is not None:
            report = next((r for r in self.outcome.stages if r.stage is Stage.SELECT), None)
        if report is None:
            return NOT_RUN
        if report.status is StageStatus.NO_FEASIBLE_DESIGN:
            if not self.rejections:
                return f"Selection ran and found no feasible design: {report.reason}"
            counts = Counter(_reason_kind(r) for r in self.rejections)
            reasons = "; ".join(f"{kind} ({n})" for kind, n in counts.most_common(4))
            return (
                f"Selection ran and found no feasible design: all {len(self.rejections)} "
                f"combinations were rejected: {reasons} (rows below)"
            )
        if report.status is StageStatus.NOT_RUN:
            return f"Selection not run: {report.reason}"
        if report.status is StageStatus.SKIPPED:
            return f"Selection was skipped: {report.reason or 'nothing to select for'}"
        return f"Selection {report.status.value}: no candidate to show"

    def _no_candidate_note(self) -> str:
        """Why `n`, `p`, `j` or `b` has nothing to act on: the status's first sentence."""
        if self.outcome is None and self.query_one("#selection-banner", Static).display:
            return (
                "A stored run keeps its ranking as text only, no candidates to step through or"
                " export; rerun it (o on History)"
            )
        return "No candidate to show or export. " + self._empty_status().split(" (rows")[0]

    @property
    def _joint_names(self) -> tuple[str, ...]:
        return tuple(self.outcome.inputs.robot.joint_names) if self.outcome else ()

    def _room(self) -> int:
        """Characters the ranking may take: the panel's width less its scrollbar (the detail
        below makes it scroll) and the table's own when the ranks overflow its `max-height`."""
        width = self.size.width or self.app.size.width
        table = self.query_one("#selection-ranking", DataTable)
        limit = table.styles.max_height
        if limit is None:
            overflows = False  # the table grows with its ranks
        elif limit.unit is Unit.CELLS:
            overflows = len(self.candidates) + 1 > limit.value  # a line per rank, the header
        else:
            overflows = True  # a relative height: assume the scrollbar
        own = table.styles.scrollbar_size_vertical if overflows else 0
        return width - self.styles.scrollbar_size_vertical - own

    def on_resize(self) -> None:
        if self.candidates and self._room() != self._ranking_room:
            self._fill_ranking()
            self.query_one("#selection-ranking", DataTable).move_cursor(row=self.index)

    def _fill_ranking(self) -> None:
        """One row per ranked candidate (the master table), fitted to the panel's width
        (`app.widgets.ranking_table`); the cursor on the shown one."""
        table = self.query_one("#selection-ranking", DataTable)
        legend = self.query_one("#selection-ranking-legend", Static)
        table.clear(columns=True)
        legend.display = False
        if not self.candidates:
            return
        self._ranking_room = self._room()
        laid_out = ranking_table(self.candidates, self._joint_names, self._ranking_room)
        table.add_columns(*laid_out.columns)
        for index, cells in enumerate(laid_out.rows):
            table.add_row(*cells, key=str(index))
        table.fixed_columns = 1
        if laid_out.condensed:
            legend.update(parts_legend(self._joint_names, self.candidates[0]))
            legend.display = True

    @on(DataTable.RowHighlighted, "#selection-ranking")
    def _highlighted(self, event: DataTable.RowHighlighted) -> None:
        event.stop()
        if 0 <= event.cursor_row < len(self.candidates) and event.cursor_row != self.index:
            self.index = event.cursor_row
            self._draw()

    def _draw(self) -> None:
        for table in self.query(DataTable):
            if table.id != "selection-ranking":
                table.clear()
        self.query_one("#selection-parts", Static).update("")
        status = self.query_one("#selection-status", Static)
        candidate = self.shown
        for widget in self.query(".candidate-only"):
            widget.display = candidate is not None  # no empty headings without a candidate
        ran = getattr(self.outcome, "selection", None) is not None
        for widget in self.query(".selection-ran"):
            widget.display = ran
        self.query_one(MarginsView).show(self.outcome, candidate)
        if candidate is None:
            status.update(self._empty_status())
            self._fill_rejections()
            return
        constraints = getattr(candidate, "active_constraints", ()) or ()
        described = [c.describe() if hasattr(c, "describe") else str(c) for c in constraints]
        violations = getattr(candidate, "limit_violations", ()) or ()
        rank = getattr(candidate, "rank", self.index + 1)
        status.update(
            f"{len(self.candidates)} ranked combinations; rank {rank} shown below"
            f"   (up/down or n/p, j jump, b export BOM)"
        )
        self.query_one("#selection-detail-title", Static).update(
            f"Rank {rank}: "
            + active_limits_line(described)
            + (f"\n! Exceeds: {'; '.join(violations)}" if violations else "")
        )
        self.query_one("#selection-parts", Static).update(
            candidate_detail(candidate, self._joint_names)
        )
        self._fill_comparison(candidate)
        self._fill_rejections()

    def _fill_comparison(self, candidate: Any) -> None:
        table = self.query_one("#selection-compare", DataTable)
        optimum = self.outcome.codesign if self.outcome else None
        rows = (
            ("Total cost", "total_cost", "total_cost"),
            ("Mean energy, J", "mean_energy", "mean_energy"),
            ("Mean duration, s", "mean_duration", "mean_duration"),
        )
        for title, own, reference in rows:
            value = getattr(candidate, own, None)
            ref = getattr(optimum, reference, None) if optimum else None
            table.add_row(
                title,
                number(value),
                number(ref),
                percent_change(value, ref) if value is not None and ref else "-",
            )
        mass = getattr(candidate, "total_mass", None)
        actuators = optimum.actuators if optimum else ()
        continuous = sum(float(a.actuator_mass) for a in actuators) if actuators else None
        table.add_row(
            "Actuator mass, kg",
            number(mass),
            number(continuous),
            percent_change(mass, continuous) if mass and continuous else "-",
        )

    def _fill_rejections(self) -> None:
        self.query_one("#selection-rejections", Static).update(rejections_detail(self.rejections))

    def action_step(self, step: int) -> None:
        """Show the next or previous ranked candidate (none: say why)."""
        if not self.candidates:
            self.notify(self._no_candidate_note(), severity="warning")
            return
        self._show_index((self.index + step) % len(self.candidates))

    def _show_index(self, index: int) -> None:
        """Highlight rank `index + 1` in the table and show its detail."""
        self.index = index
        table = self.query_one("#selection-ranking", DataTable)
        if table.row_count > index:
            table.move_cursor(row=index)
        self._draw()

    def action_jump(self) -> None:
        """Ask for a rank and show it."""
        if not self.candidates:
            self.notify(self._no_candidate_note(), severity="warning")
            return

        def jumped(rank: int | None) -> None:
            if rank is not None:
                self._show_index(rank - 1)

        self.app.push_screen(RankDialog(len(self.candidates)), jumped)

    def action_export(self) -> None:
        """Ask for a CSV path and write the shown candidate's BOM there."""
        candidate = self.shown
        if candidate is None:
            self.notify(self._no_candidate_note(), severity="warning")
            return
        start = self.export_folder / f"bom_rank{getattr(candidate, 'rank', self.index + 1)}.csv"
        self.app.push_screen(
            PathDialog("Export BOM as CSV", (".csv",), start, must_exist=False),
            lambda path: self._export_asking(path) if path is not None else None,
        )

    def _export_asking(self, path: Path) -> None:
        """Export to `path`, asking first when it would replace a file."""
        if not path.exists():
            self.export_to(path)
            return
        question = ConfirmDialog(
            "Replace the file?", f"{path.name} already exists in {path.parent}.", "Replace"
        )
        self.app.push_screen(question, lambda replace: self.export_to(path) if replace else None)

    def export_to(self, path: Path) -> None:
        """Write the shown candidate's BOM to `path`, led by the run's metadata
        (`sessions.runs.exports.bom_with_metadata`)."""
        if self.outcome is None or self.shown is None:
            return
        try:
            names = self.outcome.inputs.robot.joint_names
            write_text_atomically(path, bom_with_metadata(self.outcome, [self.shown], names))
        except OSError as error:
            self.app.push_screen(ErrorDialog.from_error("BOM export failed", error))
            return
        self.export_folder = path.parent
        self.notify(f"BOM written to {path}")
