"""The run view: which stages to run, Run / Cancel, per-stage progress, IPOPT log and plot."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

from textual import on
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.widgets import Button, Label, RichLog, SelectionList

from app.messages import RunIterated, RunStageChanged, RunStageProgressed
from app.number_format import number
from app.widgets.convergence_plot import ConvergencePlot
from app.widgets.stage_row import StageRow
from codesign.ocp.results import IterationReport
from sessions.runs.pipeline import Stage, StageStarted

STAGE_TITLES = {
    Stage.CODESIGN: "Co-design",
    Stage.COMPARE: "Table I cases",
    Stage.SELECT: "Selection",
    Stage.SIMULATE: "Simulation",
    Stage.BOM: "BOM",
}
OPTIONAL_STAGES = tuple(stage for stage in Stage if stage is not Stage.CODESIGN)
LOG_PERIOD = 0.2
"""Period of the log updates while a run goes on, s (5 Hz)."""
PLOT_PERIOD = 0.5
"""Shortest time between two convergence plot redraws, s (a redraw costs tens of ms)."""
LOG_HEADER = (
    f"{'iter':>5} {'objective':>12} {'inf_pr':>9} {'inf_du':>9} {'lg(mu)':>6} "
    f"{'alpha_pr':>9} {'time':>7}"
)


def log_line(report: IterationReport) -> str:
    """One IPOPT-style log line (a dash where the solver reports no value)."""
    mu = math.log10(report.barrier_parameter) if report.barrier_parameter > 0 else math.nan
    return (
        f"{report.iteration:>5} {number(report.objective, '>12.6g')} "
        f"{number(report.primal_infeasibility, '>9.2e')} "
        f"{number(report.dual_infeasibility, '>9.2e')} {number(mu, '>6.1f')} "
        f"{number(report.step_size, '>9.2e')} {report.elapsed:>6.1f}s"
    )


class RunPanel(Horizontal):
    """Shows a run as it happens (the run worker posts its events here); the buttons post
    `RunRequested` and `CancelRequested`."""

    @dataclass
    class RunRequested(Message):
        """The user asked to run, skipping `skip`."""

        skip: frozenset[Stage]

    class CancelRequested(Message):
        """The user asked to cancel the running pipeline."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self._written: dict[Stage, int] = {}
        self._plot_log: tuple[Stage, Sequence[IterationReport]] | None = None
        self._plotted_at = 0.0
        self._pending_lines: list[str] = []

    def compose(self) -> ComposeResult:
        with Vertical(id="run-controls"):
            yield Label("Stages (co-design always)", classes="section-title")
            yield SelectionList[Stage](
                *((STAGE_TITLES[s], s, True) for s in OPTIONAL_STAGES), id="run-stages"
            )
            with Horizontal(id="run-buttons"):
                yield Button("Run", variant="success", id="run-start")
                yield Button("Cancel", variant="error", id="run-cancel", disabled=True)
            for stage in Stage:
                yield StageRow(stage.value, STAGE_TITLES[stage])
        with Vertical(id="run-output"):
            yield RichLog(id="run-log", max_lines=5000, wrap=False, markup=False)
            yield ConvergencePlot(id="run-plot")

    def on_mount(self) -> None:
        self.set_interval(LOG_PERIOD, self._redraw_plot)

    @property
    def skip(self) -> frozenset[Stage]:
        """The optional stages the user unticked."""
        chosen = set(self.query_one("#run-stages", SelectionList).selected)
        return frozenset(stage for stage in OPTIONAL_STAGES if stage not in chosen)

    def set_running(self, running: bool) -> None:
        """Enable Run or Cancel."""
        self.query_one("#run-start", Button).disabled = running
        self.query_one("#run-cancel", Button).disabled = not running

    def begin(self, skip: frozenset[Stage], session_name: str) -> None:
        """Clear the previous run's output."""
        self._written.clear()
        self._plot_log = None
        self._pending_lines = []
        log = self.query_one("#run-log", RichLog)
        log.clear()
        log.write(f"Run of session '{session_name}' started {time.strftime('%H:%M:%S')}")
        for stage in Stage:
            self.stage_row(stage).reset(stage in skip)
        self.query_one(ConvergencePlot).show_log("", ())
        self.set_running(True)

    def stage_row(self, stage: Stage) -> StageRow:
        """The progress row of `stage`."""
        return self.query_one(f"#stage-{stage.value}", StageRow)

    def stage_started(self, stage: Stage) -> None:
        """A stage began: mark it and start its log section."""
        self.stage_row(stage).start()
        self._flush_lines()
        self.query_one("#run-log", RichLog).write(f"-- {STAGE_TITLES[stage]} --\n{LOG_HEADER}")

    def iterated(self, stage: Stage, log: Sequence[IterationReport]) -> None:
        """Write the log lines not written yet; the plot follows at most every PLOT_PERIOD."""
        written = self._written.get(stage, 0)
        self._pending_lines.extend(log_line(report) for report in log[written:])
        self._written[stage] = len(log)
        if log:
            self.stage_row(stage).iterate(log[-1].iteration)
        self._plot_log = (stage, log)

    def _flush_lines(self) -> None:
        """Write the pending log lines in one go (each write re-lays out the screen)."""
        if self._pending_lines:
            lines, self._pending_lines = self._pending_lines, []
            self.query_one("#run-log", RichLog).write("\n".join(lines))

    def _redraw_plot(self) -> None:
        self._flush_lines()
        if self._plot_log is None or not self.query_one(ConvergencePlot).is_on_screen:
            return
        if time.monotonic() - self._plotted_at < PLOT_PERIOD:
            return
        stage, log = self._plot_log
        self._plot_log = None
        self._plotted_at = time.monotonic()
        self.query_one(ConvergencePlot).show_log(STAGE_TITLES[stage], log)

    def finished(self, status: str) -> None:
        """The run ended: say so, and mark the stages that never started."""
        for stage in Stage:
            row = self.stage_row(stage)
            if row.status in {"waiting", "running"}:
                row.mark("not run")
        self.note(f"Run finished: {status}")

    def note(self, text: str) -> None:
        """Append a line to the log."""
        self._flush_lines()
        self.query_one("#run-log", RichLog).write(text)

    @on(RunIterated)
    def _iterated(self, message: RunIterated) -> None:
        message.stop()
        self.iterated(message.stage, message.log)

    @on(RunStageProgressed)
    def _progressed(self, message: RunStageProgressed) -> None:
        message.stop()
        event = message.event
        self.stage_row(event.stage).advance(event.done, event.total, event.message)

    @on(RunStageChanged)
    def _stage_changed(self, message: RunStageChanged) -> None:
        message.stop()
        event = message.event
        if isinstance(event, StageStarted):
            self.stage_started(event.stage)
        else:
            self.stage_row(event.stage).finish(event.status, event.wall_time)

    @on(Button.Pressed, "#run-start")
    def _run_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        self.post_message(self.RunRequested(self.skip))

    @on(Button.Pressed, "#run-cancel")
    def _cancel_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        self.post_message(self.CancelRequested())
