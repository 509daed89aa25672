"""The Selection tab says what happened when there is no candidate: not run, skipped, or run
and nothing feasible (with the rejection reasons by count)."""

from __future__ import annotations

from pathlib import Path

from textual.app import App, ComposeResult
from textual.widgets import Static

from app.widgets.selection_panel import NOT_RUN, SelectionPanel
from codesign.selection.candidates import SelectionResult
from codesign.selection.feasibility import Rejection
from sessions import RunStatus, load_session
from sessions.runs.inputs import problem_inputs
from sessions.runs.pipeline import PipelineOutcome, Stage, StageReport, StageStatus


class _Host(App[None]):
    def compose(self) -> ComposeResult:
        yield SelectionPanel(id="selection-panel")


def _outcome(quick_session: Path, report: StageReport, selection: SelectionResult | None):
    inputs = problem_inputs(load_session(quick_session))
    return PipelineOutcome(RunStatus.FINISHED, 1, inputs, selection=selection, stages=(report,))


async def _status(outcome: PipelineOutcome | None) -> str:
    app = _Host()
    async with app.run_test(size=(80, 24)) as pilot:
        app.query_one(SelectionPanel).show(outcome)
        await pilot.pause()
        return str(app.query_one("#selection-status", Static).render())


async def test_no_run_says_selection_has_not_run() -> None:
    assert await _status(None) == NOT_RUN


async def test_no_feasible_design_says_why_by_count(quick_session: Path) -> None:
    rejections = tuple(
        Rejection(1, "597974", f"22308{i}", f"shoulder_pitch: {kind} 9.8 N·m exceeds GP 52 C")
        for i, kind in enumerate(["peak joint torque", "peak joint torque", "RMS joint torque"])
    )
    selection = SelectionResult((), (), rejections, (), 0.1)
    report = StageReport(Stage.SELECT, StageStatus.NO_FEASIBLE_DESIGN, 0, 0.1)
    text = await _status(_outcome(quick_session, report, selection))
    assert text.startswith("Selection ran and found no feasible design: all 3 combinations")
    assert "peak joint torque (2)" in text and "RMS joint torque (1)" in text


async def test_no_candidate_parts_gives_the_stage_reason(quick_session: Path) -> None:
    reason = "no catalogue motor between 0.05 and 0.2 kg (widen catalogue.motor_families)"
    report = StageReport(Stage.SELECT, StageStatus.NO_FEASIBLE_DESIGN, 0, 0.1, reason)
    text = await _status(_outcome(quick_session, report, None))
    assert text == f"Selection ran and found no feasible design: {reason}"


async def test_a_skipped_selection_says_so(quick_session: Path) -> None:
    reason = "no converged co-design to select parts for"
    report = StageReport(Stage.SELECT, StageStatus.SKIPPED, 0, 0.0, reason)
    assert await _status(_outcome(quick_session, report, None)) == (
        f"Selection was skipped: {reason}"
    )
