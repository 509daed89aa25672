"""The run view: which stages to run, Run / Cancel, per-stage progress, a live phase line, the
co-design's solver log and convergence plot (later stages show as progress, not iterations)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

from textual import on
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.widgets import Button, Label, RichLog, SelectionList, Static

from app.messages import RunIterated, RunPhaseChanged, RunStageChanged, RunStageProgressed
from app.widgets.convergence_plot import LEGEND as CONVERGENCE_LEGEND
from app.widgets.convergence_plot import ConvergencePlot, legend_of
from app.widgets.iteration_log import log_header, log_line, solver_title
from app.widgets.phase_line import PhaseLine
from app.widgets.stage_row import StageRow, status_words
from app.widgets.tick_list import TickList
from codesign.ocp.pace import first_iteration_estimate, pace_estimate
from codesign.ocp.results import IterationReport
from sessions.runs.pipeline import (
    Stage,
    StageFinished,
    StagePhase,
    StageProgress,
    StageStarted,
)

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


_CLEAN_ENDS = frozenset({"finished", "converged", "idle"})
"""A stage row's first status word when the stage ended as asked (or was not asked for)."""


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
        self._solver = ""
        """The solver whose co-design iterations are coming ("" until the stage says)."""
        self._last_iteration = -1
        self._unit_message: dict[Stage, str] = {}

    def compose(self) -> ComposeResult:
        with Vertical(id="run-controls"):
            yield Label("Stages (co-design always)", classes="section-title")
            yield TickList[Stage](
                *((STAGE_TITLES[s], s, True) for s in OPTIONAL_STAGES), id="run-stages"
            )
            with Horizontal(id="run-buttons"):
                yield Button("Run", variant="success", id="run-start")
                yield Button("Cancel", variant="error", id="run-cancel", disabled=True)
            for stage in Stage:
                yield StageRow(stage.value, STAGE_TITLES[stage])
        with Vertical(id="run-output"):
            yield PhaseLine(id="run-phase")
            with Vertical(id="run-streams"):  # side by side from 150 columns (app.tcss)
                with Vertical(id="run-log-column"):
                    yield Static("", id="run-log-header", markup=False)
                    yield RichLog(id="run-log", max_lines=5000, wrap=False, markup=False)
                with Vertical(id="run-plot-column"):
                    yield ConvergencePlot(id="run-plot")
                    yield Static(CONVERGENCE_LEGEND, id="run-plot-legend")

    def on_mount(self) -> None:
        self.set_interval(LOG_PERIOD, self._tick)

    def _tick(self) -> None:
        self.query_one(PhaseLine).tick()
        self._redraw_plot()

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
        self._solver, self._last_iteration = "", -1
        self._unit_message.clear()
        self.query_one(PhaseLine).start("", "starting the solver process")
        self._pin_header("")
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
        """A stage began: mark it and say so (its iterations, if any, follow their header)."""
        self.stage_row(stage).start()
        self.query_one(PhaseLine).start(STAGE_TITLES[stage], "starting")
        self.note(f"-- {STAGE_TITLES[stage]} --")

    def phase(self, event: StagePhase) -> None:
        """A stage said what it does now (building the solver, solving with fatrop, ...)."""
        self.query_one(PhaseLine).start(
            STAGE_TITLES[event.stage], event.description, estimate=event.estimate
        )
        if event.solver:
            self._solver = event.solver
            self.query_one("#run-plot-legend", Static).update(legend_of(event.solver))
        self.note(f"{event.description}")

    def iterated(self, stage: Stage, log: Sequence[IterationReport]) -> None:
        """The co-design's new log lines (under a header naming the solver) and its plot, at
        most every PLOT_PERIOD; a later stage's iteration only moves its progress."""
        if not log:
            return
        if stage is not Stage.CODESIGN:
            return  # its row and the phase line count its units (tasks, cases) instead
        latest = log[-1].iteration
        self.stage_row(stage).iterate(latest)
        line = self.query_one(PhaseLine)
        line.detail(f"iteration {latest}")
        paced = pace_estimate(log) if log[-1].solver == "decomposed" else None
        if paced is not None:
            line.pace(paced.remaining)
        written = self._written.get(stage, 0)
        for report in log[written:]:
            solver = report.solver or self._solver  # the report says who made it
            if solver == "ipopt" and self._solver == "fatrop":
                # the monolithic method solves a failed fatrop solve again with IPOPT
                self._pending_lines.append("fatrop failed; solving again with IPOPT")
            again = report.iteration <= self._last_iteration  # e.g. the next multistart start
            if solver != self._solver or again or written == 0:
                self._pending_lines.append(log_header(solver))
                self._pin_header(log_header(solver).splitlines()[-1])
            self._solver = solver
            written = max(written, 1)
            self._last_iteration = report.iteration
            self._pending_lines.append(log_line(report, self._solver))
        self._written[stage] = len(log)
        self._plot_log = (stage, log)

    def _pin_header(self, columns: str) -> None:
        """Keep the iteration columns' header above the log, however far it scrolls."""
        header = self.query_one("#run-log-header", Static)
        header.update(columns)
        header.display = bool(columns)

    def _flush_lines(self, *, force: bool = False) -> None:
        """Write the pending log lines in one go, and only while the log is on screen unless
        `force` (each write that grows a RichLog re-lays out the whole screen)."""
        if not self._pending_lines:
            return
        log = self.query_one("#run-log", RichLog)
        if force or log.is_on_screen:
            lines, self._pending_lines = self._pending_lines, []
            log.write("\n".join(lines))

    def _redraw_plot(self, *, force: bool = False) -> None:
        self._flush_lines(force=force)
        if self._plot_log is None:
            return
        if not force and not self.query_one(ConvergencePlot).is_on_screen:
            return
        if not force and time.monotonic() - self._plotted_at < PLOT_PERIOD:
            return
        stage, log = self._plot_log
        self._plot_log = None
        self._plotted_at = time.monotonic()
        title = STAGE_TITLES[stage]
        if self._solver:
            title += f" ({solver_title(self._solver)})"
        self.query_one(ConvergencePlot).show_log(title, log, self._solver)

    def finished(self, status: str) -> None:
        """The run ended: say so, and mark the stage it stopped in and those never started."""
        self.stopped(status)
        # "Run finished" alone for a clean run; the stages that ended otherwise are named (a
        # selection that found nothing must not read like one that found a winner)
        others = [
            f"{STAGE_TITLES[stage]}: {row.status}"
            for stage in Stage
            if (row := self.stage_row(stage)).status.split(" ")[0] not in _CLEAN_ENDS
        ]
        self.note(f"Run {status}" + (f" ({'; '.join(others)})" if others else ""))

    def stopped(self, status: str) -> None:
        """The run is over ("finished", "cancelled", "not started", "failed"): no stage left
        waiting or running, the phase line still (it says "Run <status>"), Run enabled."""
        self.set_running(False)
        for stage in Stage:
            row = self.stage_row(stage)
            if row.status == "waiting":
                row.mark("not run")
            elif row.status not in {"idle", "skipped"} and not row.ended:
                row.mark(status if status == "cancelled" else "not finished")
        self._redraw_plot(force=True)
        self.query_one(PhaseLine).stop(f"Run {status}")

    def progressed(self, event: StageProgress) -> None:
        """A stage finished some of its units: its row, and the phase line with the pace."""
        if event.within_iteration:
            # counts from 0 again each outer iteration: no pace, the co-design's clock runs on
            trial = self._last_iteration + 1
            line = self.query_one(PhaseLine)
            line.detail(f"outer iteration {trial}: {event.done}/{event.total} tasks solved")
            first = first_iteration_estimate(event.done, event.total, line.elapsed())
            if trial == 0 and first is not None:
                line.pace(first.remaining)
            return
        self.stage_row(event.stage).advance(event.done, event.total, event.message)
        line = self.query_one(PhaseLine)
        if self._unit_message.get(event.stage) != event.message:
            self._unit_message[event.stage] = event.message
            line.start(STAGE_TITLES[event.stage], event.message or "working")
        line.detail(f"{event.done}/{event.total} done", units=(event.done, event.total))

    def note(self, text: str) -> None:
        """Append a line to the log (after the pending ones)."""
        self._flush_lines(force=True)
        self.query_one("#run-log", RichLog).write(text)

    @on(RunIterated)
    def _iterated(self, message: RunIterated) -> None:
        message.stop()
        self.iterated(message.stage, message.log)

    @on(RunStageProgressed)
    def _progressed(self, message: RunStageProgressed) -> None:
        message.stop()
        self.progressed(message.event)

    @on(RunPhaseChanged)
    def _phase_changed(self, message: RunPhaseChanged) -> None:
        message.stop()
        self.phase(message.event)

    @on(RunStageChanged)
    def _stage_changed(self, message: RunStageChanged) -> None:
        message.stop()
        event = message.event
        if isinstance(event, StageStarted):
            self.stage_started(event.stage)
        else:
            self.stage_finished(event)

    def stage_finished(self, event: StageFinished) -> None:
        """A stage ended: its row, the phase line, and one log line."""
        self.stage_row(event.stage).finish(event.status, event.wall_time, event.reason)
        title = STAGE_TITLES[event.stage]
        status = status_words(event.status)
        self.query_one(PhaseLine).start(title, f"{status} in {event.wall_time:.1f} s")
        why = f": {event.reason}" if event.reason else ""
        self.note(f"{title}: {status} in {event.wall_time:.1f} s{why}")

    @on(Button.Pressed, "#run-start")
    def _run_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        self.post_message(self.RunRequested(self.skip))

    @on(Button.Pressed, "#run-cancel")
    def _cancel_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        self.post_message(self.CancelRequested())
