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


async def test_a_rejected_joint_shows_what_to_relax(quick_session: Path) -> None:
    """The margins view appears with the engine's relax line when a joint has no pair left."""
    from app.widgets.margins_view import MarginsView
    from catalogues.friction import PAPER_PAIRINGS
    from catalogues.loading import load_catalogue
    from codesign.selection.feasibility import pair_rejections
    from codesign.selection.loads import JointLoads
    from codesign.selection.relax import relaxation

    catalogue = load_catalogue()
    loads = JointLoads.from_arrays(2, "elbow_pitch", [[3.0]], [[0.0]], ["hold"], [[10.0]])
    motors = catalogue.filter_motors(selectable_only=True)
    rejections = tuple(
        pair_rejections(loads, catalogue.motor("339287"), catalogue.gearhead("203119"))
    )
    relax = relaxation(
        loads, rejections, (0.11, 26.0), motors, catalogue,
        count=1, pairings=PAPER_PAIRINGS, tolerance=0.0, ambient=25.0,
    )  # fmt: skip
    selection = SelectionResult((), (), rejections, (), 0.1, relaxations=(relax,))
    report = StageReport(Stage.SELECT, StageStatus.NO_FEASIBLE_DESIGN, 0, 0.1)
    app = _Host()
    async with app.run_test(size=(120, 40)) as pilot:
        app.query_one(SelectionPanel).show(_outcome(quick_session, report, selection))
        await pilot.pause()
        view = app.query_one(MarginsView)
        assert view.display
        text = str(app.query_one("#margins-relax", Static).render())
    assert text.startswith("What to relax: elbow_pitch: all 1 catalogue pairs rejected")
    assert "more winding temperature" in text and "kg heavier motor" in text


async def test_margins_view_is_hidden_without_a_run() -> None:
    from app.widgets.margins_view import MarginsView

    app = _Host()
    async with app.run_test(size=(80, 24)) as pilot:
        app.query_one(SelectionPanel).show(None)
        await pilot.pause()
        assert not app.query_one(MarginsView).display


async def test_a_candidate_shows_every_check_per_joint(quick_session: Path) -> None:
    from textual.widgets import DataTable

    from app.widgets.margins_view import MarginsView
    from catalogues.loading import load_catalogue
    from codesign.model.actuation import discrete_actuator
    from codesign.selection.candidates import Candidate
    from codesign.selection.loads import JointLoads
    from codesign.selection.margins import Check, pair_margins
    from codesign.selection.options import JointParts

    catalogue = load_catalogue()
    pairs = [("339287", "203118"), ("597974", "223083"), ("339287", "203119")]
    parts = tuple(
        JointParts(j, catalogue.motor(m), catalogue.gearhead(g)) for j, (m, g) in enumerate(pairs)
    )
    margins = tuple(
        pair_margins(
            JointLoads.from_arrays(p.joint, "j", [[1.0, -1.0]], [[1.0, 0.0]], ["t"], [[1.0, 1.0]]),
            p.motor,
            p.gearhead,
        )
        for p in parts
    )
    candidate = Candidate(
        rank=1,
        parts=parts,
        actuators=tuple(discrete_actuator(p.motor, p.gearhead) for p in parts),
        margins=margins,
    )
    selection = SelectionResult((candidate,), (), (), (), 0.1)
    report = StageReport(Stage.SELECT, StageStatus.FINISHED, 0, 0.1)
    app = _Host()
    async with app.run_test(size=(120, 40)) as pilot:
        app.query_one(SelectionPanel).show(_outcome(quick_session, report, selection))
        await pilot.pause()
        assert app.query_one(MarginsView).display
        table = app.query_one("#margins-table", DataTable)
        assert [str(c.label) for c in table.columns.values()] == [
            "Joint", "Check", "Margin", "Asked of limit",
        ]  # fmt: skip
        rows = [[str(cell) for cell in table.get_row_at(i)] for i in range(table.row_count)]
    checked = [m for m in margins[0].margins if m.checked]
    assert len(rows) == sum(1 + sum(m.checked for m in pair.margins) for pair in margins)
    assert rows[0][:2] == ["base_yaw", "winding steady / peak"]
    speed = next(row for row in rows[: 1 + len(checked)] if row[1] == "motor speed")
    expected = margins[0].margin(Check.MOTOR_SPEED)
    assert expected is not None
    assert speed[2].startswith(f"{100 * expected.margin:+.0f} %")
    for joint in range(len(margins)):  # one tightest per joint
        first = sum(1 + sum(m.checked for m in pair.margins) for pair in margins[:joint])
        block = rows[first : first + 1 + sum(m.checked for m in margins[joint].margins)]
        assert sum("◀" in row[2] for row in block) == 1


async def test_active_limits_say_what_was_checked(recorded_run) -> None:
    """ "Active constraints: none" was a bare claim: the line names the limits checked and the
    tolerance, and lists every joint whose motor torque rides on its peak limit (checked here
    from the trajectories, 3 tau_nom per the paper's (14))."""
    import numpy as np

    outcome = recorded_run.outcome
    assert outcome.selection is not None and outcome.selection.candidates
    winner = outcome.selection.candidates[0]
    names = outcome.inputs.robot.joint_names
    on_torque_limit = [
        name
        for j, (name, actuator) in enumerate(zip(names, winner.actuators, strict=True))
        if np.any(
            np.concatenate([np.abs(t.tau_m[:, j]) for t in winner.result.tasks])
            >= (1 - 1e-3) * 3.0 * float(actuator.nominal_torque)
        )
    ]
    app = _Host()
    async with app.run_test(size=(80, 24)) as pilot:
        app.query_one(SelectionPanel).show(outcome)
        await pilot.pause()
        text = str(app.query_one("#selection-detail-title", Static).render())
    assert "motor torque, power and voltage limits within 0.1%" in text
    for name in on_torque_limit:
        assert f"{name}: torque limit active" in text
    if not winner.active_constraints:
        assert "Active limits: none (" in text
