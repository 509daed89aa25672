"""The run panel's phase line: the co-design's rough estimate until the pace of its first outer
iterations is known, then the time left at that pace (the rule: `codesign.ocp.pace`)."""

from __future__ import annotations

import re

from textual.app import App, ComposeResult

from app.widgets.phase_line import PhaseLine
from app.widgets.run_panel import RunPanel
from codesign.ocp.pace import WARM_ITERATIONS_NEEDED
from codesign.ocp.results import IterationReport
from sessions.runs.pipeline import (
    TASKS_AT_TRIAL_DESIGN,
    Stage,
    StagePhase,
    StageProgress,
    StageStarted,
)


class PanelApp(App[None]):
    def compose(self) -> ComposeResult:
        yield RunPanel()


def _report(iteration: int, elapsed: float) -> IterationReport:
    return IterationReport(iteration, 10.0, 0.0, 1e-3, float("nan"), 0.3, elapsed, "decomposed")


def _solving(app: PanelApp) -> tuple[RunPanel, PhaseLine]:
    """The panel of a run whose decomposed co-design just started solving (rough: 20 s)."""
    panel = app.query_one(RunPanel)
    panel.begin(frozenset(), "pace")
    panel.stage_started(StageStarted(Stage.CODESIGN).stage)
    panel.phase(StagePhase(Stage.CODESIGN, "solving: decomposed", True, 20.0, "decomposed"))
    return panel, app.query_one(PhaseLine)


async def test_the_rough_estimate_gives_way_to_the_pace_of_the_first_iterations() -> None:
    app = PanelApp()
    async with app.run_test(size=(120, 40)) as pilot:
        panel, line = _solving(app)
        assert "of about 20 s (rough estimate)" in line.text
        log = [_report(0, 150.0)]  # the cold iteration: 150 s, then 5 s per warm one
        for iteration in range(1, WARM_ITERATIONS_NEEDED + 1):
            panel.iterated(Stage.CODESIGN, log)
            assert "rough estimate" in line.text, "no pace before enough warm iterations"
            log = [*log, _report(iteration, 150.0 + 5.0 * iteration)]
        panel.iterated(Stage.CODESIGN, log)
        await pilot.pause()
        assert "rough estimate" not in line.text
        # 9 iterations left of the 12 expected, 5 s each; it counts down from there
        assert re.search(r"about 4\d s left \(pace of the first iterations\)", line.text), line.text


def _tasks(done: int, total: int) -> StageProgress:
    return StageProgress(Stage.CODESIGN, done, total, TASKS_AT_TRIAL_DESIGN, within_iteration=True)


async def test_iteration_0s_tasks_replace_the_rough_estimate_before_the_first_outer_row() -> None:
    app = PanelApp()
    async with app.run_test(size=(120, 40)) as pilot:
        panel, line = _solving(app)
        panel.progressed(_tasks(3, 8))
        assert "rough estimate" in line.text, "3 of 8 solved: too few to pace"
        panel.progressed(_tasks(4, 8))
        await pilot.pause()
        assert "rough estimate" not in line.text
        assert "left (pace of the first iterations)" in line.text, line.text
        assert "outer iteration 0: 4/8 tasks solved" in line.text
