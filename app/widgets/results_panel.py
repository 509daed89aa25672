"""The results view: design per joint, per-task metrics, Table I and torque-speed plots."""

from __future__ import annotations

__all__ = ["PlotSource", "ResultsPanel", "trajectory_sources"]

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical, VerticalScroll
from textual.widgets import DataTable, Label, Static

from app.formatting import number, percent_change
from app.widgets import stored_run_view as stored
from app.widgets.energy_split_table import LEGEND as ENERGY_LEGEND
from app.widgets.energy_split_table import EnergySplitTable
from app.widgets.held_out_rows import held_out_rows
from app.widgets.margins_view import FittedThermalTable
from app.widgets.multistart_view import MultistartView
from app.widgets.plot_sources import PlotSource, trajectory_sources
from app.widgets.run_warnings_view import (
    RunWarningsView,
    design_mark,
    missed_mark,
    simulation_mark,
    task_miss_mark,
)
from app.widgets.stage_row import status_words
from app.widgets.torque_speed_plot import TorqueSpeedView
from codesign.ocp.results import SolveResult
from codesign.studies.compare import CASE_TITLES, Case
from sessions.runs.pipeline import PipelineOutcome
from sessions.runs.run_warnings import RunWarnings, run_warnings
from sessions.runs.stored_view import StoredRunView

NO_RESULTS = "No results yet: run the session (F5)."
DESIGN_TITLE = "Design per joint (initial -> optimised; (!): see warnings)"

FIRST_SOURCE = "co-design"
"""The plot opens on the co-design (the design the run is about), not the baseline."""


class ResultsPanel(VerticalScroll):
    """Shows a run's outcome; `show` is called by the screen when a run ends."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding(
            "left_square_bracket",
            "joint(-1)",
            "Prev joint",
            id="results.prev_joint",
            tooltip="Torque-speed plot of the previous joint",
        ),
        Binding(
            "right_square_bracket",
            "joint(1)",
            "Next joint",
            id="results.next_joint",
            tooltip="Torque-speed plot of the next joint",
        ),
        Binding(
            "v",
            "source",
            "Switch source",
            id="results.source",
            tooltip="Cycle baseline / TO / co-design / selected parts",
        ),
        Binding(
            "z",
            "zoom",
            "Zoom",
            id="results.zoom",
            tooltip="Torque-speed plot: the whole motor envelope or the data alone",
        ),
        Binding(
            "l",
            "latest",
            "Latest run",
            id="results.latest",
            tooltip="Show the latest run again (after reopening a stored run from History)",
        ),
    ]

    def __init__(self, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.outcome: PipelineOutcome | None = None
        self.joint = 0
        self.source_index = 0
        self.zoomed = False
        self.warnings = RunWarnings()
        self.stored: StoredRunView | None = None
        """The stored run shown (reopened from History), or None."""

    def compose(self) -> ComposeResult:
        yield Static("", id="results-banner", classes="stored-banner", markup=False)
        yield Static(NO_RESULTS, id="results-status", markup=False)
        yield RunWarningsView(id="results-warnings")
        yield MultistartView(id="results-multistart")
        with Vertical(id="results-body"):  # side by side from 150 columns (app.tcss)
            with Vertical(id="results-tables"):
                yield Label(DESIGN_TITLE, id="results-design-title", classes="section-title")
                design = self._table(
                    "results-design",
                    "Joint",
                    "Motor mass, kg",
                    "Gear ratio",
                    "K_m, N·m/√W",
                    "Act. mass, kg",
                )
                design.fixed_columns = 1  # the joint stays in view should the table scroll
                yield design
                yield Label("Tasks (co-design)", classes="section-title")
                yield self._table(
                    "results-tasks",
                    "Task",
                    "Energy, J",
                    "Duration, s",
                    "Cost",
                    "Pos. error, mm",
                )
                yield Label("Table I: mean per task", classes="section-title")
                yield self._table(
                    "results-cases", "Case", "Energy, J", "Duration, s", "Cost", "Energy Δ"
                )
                yield Label(
                    "Energy split per case and task (sums to the energy)", classes="section-title"
                )
                yield EnergySplitTable(id="results-energy-split")
                yield Static(ENERGY_LEGEND, id="results-energy-legend")
                yield Label(
                    "10 kHz simulation check (simulated vs optimiser)", classes="section-title"
                )
                yield self._table(
                    "results-simulation",
                    "Task",
                    "Energy, J",
                    "Pred., J",
                    "Cost",
                    "Pred. cost",
                    "Pos. error, mm",
                )
            with Vertical(id="results-plots"):
                yield Label(
                    "Torque-speed ([ ] joint, v source)",
                    id="results-plot-title",
                    classes="section-title",
                )
                yield TorqueSpeedView(id="results-plot")
                yield FittedThermalTable(id="results-thermal")

    @staticmethod
    def _table(table_id: str, *columns: str) -> DataTable[str]:
        table: DataTable[str] = DataTable(id=table_id, cursor_type="row", zebra_stripes=True)
        table.add_columns(*columns)
        return table

    @staticmethod
    def _pin_summary(table: DataTable[str]) -> None:
        """Keep the first row (the mean or median) under the header while the task rows
        scroll (tables show at most 16 rows). Set only once the row exists: Textual fails to
        draw an empty table with a fixed row."""
        table.fixed_rows = 1

    def show(self, outcome: PipelineOutcome | None) -> None:
        """Fill every table and the plot from `outcome`."""
        self.outcome, self.joint, self.stored = outcome, 0, None
        self.scroll_home(animate=False)  # a new run (or none) reads from its status down
        self.query_one("#results-banner", Static).display = False
        labels = tuple(trajectory_sources(outcome)) if outcome else ()
        self.source_index = labels.index(FIRST_SOURCE) if FIRST_SOURCE in labels else 0
        for table in self.query(DataTable):
            table.fixed_rows = 0
            table.clear()
        self.query_one("#results-design-title", Label).update(DESIGN_TITLE)
        if outcome is None:
            self.query_one("#results-status", Static).update(NO_RESULTS)
            self.query_one(RunWarningsView).show(None)
            self.query_one(MultistartView).show(None)
            self.query_one(FittedThermalTable).show(None)  # no stale rows of an earlier run
            self._plot()
            return
        self.query_one("#results-status", Static).update(self._status_text(outcome))
        self.warnings = run_warnings(outcome)
        self.query_one(RunWarningsView).show(self.warnings)
        self.query_one(MultistartView).show(getattr(outcome, "multistart", None))
        if outcome.codesign is not None:
            self._fill_design(outcome, outcome.codesign)
            self._fill_tasks(outcome.codesign)
        self._fill_cases(outcome)
        self.query_one(EnergySplitTable).show(outcome.comparison)
        self._fill_simulation(outcome)
        self.query_one(FittedThermalTable).show(outcome)
        self._plot()

    def show_stored(self, view: StoredRunView) -> None:
        """Fill the tables from a stored run's summaries, under a banner naming the run."""
        self.show(None)
        self.stored = view
        banner = self.query_one("#results-banner", Static)
        banner.update(stored.banner_text(view))
        banner.display = True
        self.query_one("#results-status", Static).update(stored.results_status(view))
        self.query_one("#results-design-title", Label).update("Design per joint (optimised)")
        stored.fill_design(self.query_one("#results-design", DataTable), view)
        stored.fill_tasks(self.query_one("#results-tasks", DataTable), view)
        stored.fill_cases(self.query_one("#results-cases", DataTable), view)
        simulation = self.query_one("#results-simulation", DataTable)
        stored.fill_simulation(simulation, view)
        if view.simulation_medians is not None:
            self._pin_summary(simulation)
        self.query_one(TorqueSpeedView).show(None, 0, f"stored run {view.run_id}: not replotted")

    def action_latest(self) -> None:
        """Ask the screen for the latest run."""
        self.post_message(stored.LatestRunRequested())

    @staticmethod
    def _status_text(outcome: PipelineOutcome) -> str:
        lines = [
            f"Run {outcome.run_id or '(not stored)'}: {outcome.status.value}   "
            + "  ".join(
                f"{stage.value} {status_words(status)} {wall:.1f}s"
                for stage, status, wall in outcome.stage_status
            )
        ]
        solve = outcome.codesign
        if solve is not None:
            lines.append(
                f"Co-design {solve.status.value} in {solve.iterations} iterations, "
                f"{solve.wall_time:.1f} s; total cost {number(solve.total_cost)}; "
                f"max dynamics residual {solve.max_dynamics_residual:.1e} N·m; "
                f"max constraint violation {solve.max_constraint_violation:.1e}"
            )
            lines.extend(f"! {warning}" for warning in solve.warnings)
        lines.extend(f"! {warning}" for warning in outcome.inputs.warnings)
        return "\n".join(lines)

    def _fill_design(self, outcome: PipelineOutcome, solve: SolveResult) -> None:
        """One row per joint; an initial design shared by every joint goes into the title
        instead of each cell (the table then fits 80 columns with six joints)."""
        table = self.query_one("#results-design", DataTable)
        initial = outcome.inputs.initial_design
        masses, ratios = set(initial.motor_mass.tolist()), set(initial.gear_ratio.tolist())
        shared = len(masses) == 1 and len(ratios) == 1
        self.query_one("#results-design-title", Label).update(
            f"Design per joint (from motor {initial.motor_mass[0]:.3g} kg, ratio "
            f"{initial.gear_ratio[0]:.3g}; (!): see warnings)"
            if shared
            else DESIGN_TITLE
        )
        design = solve.design
        for index, name in enumerate(outcome.inputs.robot.joint_names):
            actuator = solve.actuators[index] if index < len(solve.actuators) else None
            mass = f"{design.motor_mass[index]:.3g}" if design is not None else "-"
            ratio = f"{design.gear_ratio[index]:.3g}" if design is not None else "-"
            if not shared:
                mass = f"{initial.motor_mass[index]:.3g} -> {mass}"
                ratio = f"{initial.gear_ratio[index]:.3g} -> {ratio}"
            table.add_row(
                name,
                mass + design_mark(self.warnings, name, "motor_mass"),
                ratio + design_mark(self.warnings, name, "gear_ratio"),
                number(float(actuator.motor_constant)) if actuator else "-",
                number(float(actuator.actuator_mass)) if actuator else "-",
            )

    def _fill_tasks(self, solve: SolveResult) -> None:
        table = self.query_one("#results-tasks", DataTable)
        table.add_row(
            f"mean of {len(solve.tasks)}",
            number(solve.mean_energy),
            number(solve.mean_duration),
            number(solve.mean_cost),
            "",
        )
        self._pin_summary(table)
        for index, task in enumerate(solve.tasks):
            table.add_row(
                task.name + task_miss_mark(self.warnings, index),
                number(task.energy),
                number(task.duration),
                number(task.cost),
                number(1e3 * task.position_error, 3),
            )

    def _fill_cases(self, outcome: PipelineOutcome) -> None:
        table = self.query_one("#results-cases", DataTable)
        if outcome.comparison is None:
            table.add_row("Table I comparison was not run", "", "", "", "")
            return
        baseline = outcome.comparison.case(Case.BASELINE)
        for case in outcome.comparison.cases:
            table.add_row(
                CASE_TITLES[case.case]
                + ("" if case.all_usable else " (!)")
                + missed_mark(self.warnings, case.case),
                number(case.mean_energy),
                number(case.mean_duration),
                number(case.mean_cost),
                percent_change(case.mean_energy, baseline.mean_energy) if baseline else "-",
            )
        for row in held_out_rows(outcome.comparison):
            table.add_row(*row)

    def _fill_simulation(self, outcome: PipelineOutcome) -> None:
        table = self.query_one("#results-simulation", DataTable)
        report = getattr(outcome, "simulation", None)
        if report is None:
            table.add_row("Simulation was not run", "", "", "", "", "")
            return
        table.add_row(
            "median error",
            f"{report.energy_rel_error_median:.1%}",
            "",
            f"{report.cost_rel_error_median:.1%}",
            "",
            "",
        )
        self._pin_summary(table)
        for index, task in enumerate(report.tasks):
            table.add_row(
                task.name + simulation_mark(self.warnings, index),
                number(task.energy),
                number(task.predicted_energy),
                number(task.cost),
                number(task.predicted_cost),
                number(1e3 * task.position_error, 3),
            )

    def _plot(self) -> None:
        plot = self.query_one(TorqueSpeedView)
        sources = trajectory_sources(self.outcome) if self.outcome else {}
        if not sources or self.outcome is None:
            plot.show(None, 0, "no trajectories yet")
            return
        labels = list(sources)
        label = labels[self.source_index % len(labels)]
        joints = self.outcome.inputs.robot.joint_names
        self.joint %= len(joints)
        self.query_one("#results-plot-title", Label).update(
            f"Torque-speed: {joints[self.joint]}, {label}  ([ ] joint, v source: "
            f"{' / '.join(labels)})"
        )
        source = sources[label]
        plot.show(
            source.result,
            self.joint,
            f"{joints[self.joint]} ({label})",
            actuator=source.actuators[self.joint],
            zoomed=self.zoomed,
        )

    @property
    def source_labels(self) -> tuple[str, ...]:
        """The plot sources this outcome has, in the order `v` cycles them."""
        return tuple(trajectory_sources(self.outcome)) if self.outcome else ()

    @property
    def source_label(self) -> str | None:
        """The source plotted now."""
        labels = self.source_labels
        return labels[self.source_index % len(labels)] if labels else None

    def action_joint(self, step: int) -> None:
        """Plot the previous or next joint."""
        self.joint += step
        self._plot()

    def action_zoom(self) -> None:
        """Show the whole motor envelope, or zoom on the data."""
        self.zoomed = not self.zoomed
        self._plot()

    def action_source(self) -> None:
        """Cycle baseline / baseline + TO / co-design / selected parts (those the run has)."""
        self.source_index += 1
        self._plot()
