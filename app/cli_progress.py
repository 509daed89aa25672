"""The batch run's progress on stderr: stage lines, solver iterations at most ~10 a second, and
the decomposed co-design's time left from its own pace (`codesign.ocp.pace`)."""

from __future__ import annotations

import time

from rich.console import Console

from app.cli_render import report_line
from app.number_format import number
from codesign.ocp.pace import (
    EXPECTED_OUTER_ITERATIONS,
    OUTER_SOLVER,
    PaceEstimate,
    first_iteration_estimate,
    moved_much,
    pace_estimate,
)
from codesign.ocp.results import IterationReport
from sessions.runs.pipeline import (
    PipelineEvent,
    Stage,
    StageFinished,
    StageIteration,
    StagePhase,
    StageProgress,
    StageStarted,
)


class ProgressPrinter:
    """Prints pipeline events on stderr: stage lines, and at most ~10 iteration lines a second.

    Iteration lines follow a header printed once per stage, and fit an 80-column terminal:
    `iter objective inf_pr inf_du mu alpha` for a solver's iterations, `iter objective
    violation proj_grad radius` for the decomposed co-design's outer iterations. Once the
    decomposed co-design's pace is known (`codesign.ocp.pace`) one line says the time left,
    and again only if its whole-time estimate moves by more than 2x.
    """

    def __init__(self, console: Console, *, quiet: bool = False, interval: float = 0.1) -> None:
        self._console, self._quiet, self._interval = console, quiet, interval
        self._last = -float("inf")
        self._headed: set[Stage] = set()
        self._solver: dict[Stage, str] = {}
        self._outer: dict[Stage, list[IterationReport]] = {}
        """The decomposed co-design's outer iterations so far, per stage."""
        self._paced: dict[Stage, float] = {}
        """The whole-time estimate last printed from the pace, s, per stage."""
        self._solving_since: dict[Stage, float] = {}
        """When each stage's solver started (time.monotonic), for iteration 0's pace."""

    def __call__(self, event: PipelineEvent) -> None:
        if isinstance(event, StageIteration):
            self._iteration(event)
        elif isinstance(event, StageStarted):
            self._line(f"{event.stage.value}: started")
        elif isinstance(event, StageProgress):
            if event.within_iteration:
                # the outer-iteration table follows the co-design already; iteration 0's
                # pace may say the time left before the table starts
                self._first_iteration_pace(event)
                return
            detail = f"{event.message} " if event.message else ""
            self._line(f"{event.stage.value}: {detail}({event.done}/{event.total} done)")
        elif isinstance(event, StageFinished):
            self._line(_finished_line(event))
        elif isinstance(event, StagePhase):
            if event.solver:
                self._solver[event.stage] = event.solver
                self._solving_since[event.stage] = time.monotonic()
            rough = f" (rough estimate {event.estimate:.0f} s)" if event.estimate else ""
            self._line(f"{event.stage.value}: {event.description}{rough}")

    def warnings(self, lines: tuple[str, ...]) -> None:
        """The warnings known before any solve, printed before the first stage starts."""
        if not self._quiet:
            for line in lines:
                report_line("warning", line)

    def notice(self) -> None:
        """Say that Ctrl-C was seen and the run is stopping."""
        self._line("interrupt: stopping at the next solver iteration (Ctrl-C again to abort)")

    def _iteration(self, event: StageIteration) -> None:
        paced = self._pace(event)
        now = time.monotonic()
        if now - self._last < self._interval and paced is None:
            return
        self._last = now
        stage = event.stage.value
        outer = self._solver.get(event.stage) == OUTER_SOLVER
        if event.stage not in self._headed:
            self._headed.add(event.stage)
            self._line(f"{stage}: {OUTER_HEADER if outer else ITERATION_HEADER}")
        report = event.report
        if outer:
            self._line(
                f"{stage}: {report.iteration:5d} {number(report.objective, '13.6e')}"
                f" {number(report.primal_infeasibility, '9.2e')}"
                f" {number(report.dual_infeasibility, '9.2e')} {number(report.step_size, '9.2e')}"
            )
            if paced is not None:
                self._line(f"{stage}: {_pace_line(paced)}")
            return
        self._line(
            f"{stage}: {report.iteration:5d} {number(report.objective, '13.6e')}"
            f" {number(report.primal_infeasibility, '9.2e')}"
            f" {number(report.dual_infeasibility, '9.2e')}"
            f" {number(report.barrier_parameter, '8.1e')} {number(report.step_size, '5.2f')}"
        )

    def _pace(self, event: StageIteration) -> PaceEstimate | None:
        """The decomposed co-design's revised estimate when it is to be printed now: first
        known, or its whole time moved by more than 2x since it was printed."""
        if event.report.solver != OUTER_SOLVER:
            return None
        log = self._outer.setdefault(event.stage, [])
        if event.report.iteration == 0:
            log.clear()  # the next co-design (a multistart run's refinement)
            self._paced.pop(event.stage, None)
        log.append(event.report)
        estimate = pace_estimate(log)
        if estimate is None:
            return None
        shown = self._paced.get(event.stage)
        if shown is not None and not moved_much(shown, estimate.total):
            return None
        self._paced[event.stage] = estimate.total
        return estimate

    def _first_iteration_pace(self, event: StageProgress) -> None:
        """Print the co-design's time left once from the pace of its iteration 0's tasks."""
        stage = event.stage
        if self._outer.get(stage) or stage in self._paced or stage not in self._solving_since:
            return
        elapsed = time.monotonic() - self._solving_since[stage]
        estimate = first_iteration_estimate(event.done, event.total, elapsed)
        if estimate is None:
            return
        self._paced[stage] = estimate.total
        self._line(
            f"{stage.value}: about {estimate.remaining:.0f} s left (pace of the first outer"
            f" iteration: {estimate.solved} of {estimate.tasks} tasks in {elapsed:.0f} s;"
            f" {estimate.total:.0f} s in all)"
        )

    def _line(self, text: str) -> None:
        if not self._quiet:
            self._console.print(text, markup=False)


def _finished_line(event: StageFinished) -> str:
    """'select: finished in 1.20 s', or with its reason 'select: not run (0.03 s): 1024 ...'."""
    stage, wall = event.stage.value, f"{event.wall_time:.2f} s"
    if event.reason:
        return f"{stage}: {event.status.replace('_', ' ')} ({wall}): {event.reason}"
    return f"{stage}: {event.status} in {wall}"


def _pace_line(estimate: PaceEstimate) -> str:
    """'about 70 s left (pace of outer iterations 1-2: 7.3 s each, about 12 expected; 126 s
    in all)'."""
    return (
        f"about {estimate.remaining:.0f} s left (pace of outer iterations 1-{estimate.done}:"
        f" {estimate.per_iteration:.1f} s each, about {EXPECTED_OUTER_ITERATIONS} expected;"
        f" {estimate.total:.0f} s in all)"
    )


ITERATION_HEADER = (
    f"{'iter':>5} {'objective':>13} {'inf_pr':>9} {'inf_du':>9} {'mu':>8} {'alpha':>5}"
)
OUTER_HEADER = f"{'iter':>5} {'objective':>13} {'violation':>9} {'proj_grad':>9} {'radius':>9}"
