"""What the screen says matches what runs (issue 27): labels name the solver that runs, ticks
read [x]/[ ], the motor-mass fit floor is refused at the field, dialog errors name their
field, ? opens the current view's keys first, b without a feasible candidate says so, and
numbers are in fixed notation with their units."""

from __future__ import annotations

import math
from pathlib import Path

from textual.widgets import Input, Label, Markdown, Static

from app.dialogs.task_dialog import TaskDialog
from app.main import CodesignApp
from app.screens.help_screen import HelpScreen
from app.screens.main_screen import MainScreen
from app.widgets.selection_panel import SelectionPanel
from codesign.numbers import fixed, fixed_range, signed_percent
from codesign.selection.margins import Check
from sessions import RunStatus
from sessions.runs.inputs import problem_inputs
from sessions.runs.pipeline import PipelineOutcome, Stage, StageStatus
from sessions.runs.stage_outcomes import StageReport
from tests.tui.conftest import wait_for
from tests.tui.fake_runner import FakeRunner


def _main(app: CodesignApp) -> MainScreen:
    screen = app.screen_stack[1]
    assert isinstance(screen, MainScreen)
    return screen


def _text(widget: Static | Label) -> str:
    return str(widget.render())


async def test_solver_labels_and_ticks(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("3")
        screen = _main(app)
        assert screen.controller.spec.solver.codesign_solver == "fatrop"
        labels = [_text(label) for label in screen.query(".field-label")]
        assert "fatrop max iterations" in labels and "fatrop tolerance" in labels
        assert not any("IPOPT" in label for label in labels), "IPOPT does not run here"
        families = screen.query_one("#setting-families")
        ticked = set(screen.controller.spec.catalogue.motor_families)
        for row in range(min(families.option_count, 5)):
            option = families.get_option_at_index(row)
            mark = families.render_line(row).text[:3]
            assert mark == ("[x]" if option.value in ticked else "[ ]"), (row, mark)


async def test_the_fit_floor_is_refused_at_the_field(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("3")
        screen = _main(app)
        field = screen.query_one("#setting-mass_min", Input)
        field.focus()
        field.value = ""
        await pilot.press("0", "full_stop", "0", "8")
        await pilot.pause()
        error = _text(screen.query_one("#settings-error", Static))
        assert error.startswith("Motor mass min, kg: refused: Motor mass min 0.08"), error
        assert "design." not in error, "the field's name, not the session key"
        assert "0.08507 kg, where a catalogue fit turns non-positive" in error
        await pilot.press("f5")
        await pilot.pause()
        assert not app.runner.runs, "the refused field blocks the run"  # type: ignore[attr-defined]


async def test_task_dialog_errors_name_their_field(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("2", "a")
        dialog = app.screen
        assert isinstance(dialog, TaskDialog)
        weight = dialog.query_one("#task-weight", Input)
        weight.value = "heavy"
        error = dialog.query_one("#task-error", Static)
        await wait_for(pilot, lambda: bool(_text(error)), what="the check")
        assert _text(error).startswith("Weight: could not convert string to float")
        weight.value = "1"
        dialog.query_one("#task-target", Input).value = "0.1, 0.2"
        await wait_for(pilot, lambda: _text(error).startswith("Target:"), what="the check")
        assert _text(error) == "Target: expected 3 numbers, got 2"


async def test_help_opens_on_the_current_view(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("6", "question_mark")
        await pilot.pause()
        assert isinstance(app.screen, HelpScreen)
        markdown = app.screen.query_one(Markdown).source
        assert markdown.startswith("# Keys of the Selection view\n\n| Key | Action |")
        assert "Write the shown combination's bill of materials" in markdown.split("# codesign")[0]


async def test_b_without_a_feasible_candidate_says_so(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        screen = _main(app)
        report = StageReport(
            Stage.SELECT, StageStatus.NO_FEASIBLE_DESIGN, 0, 0.0, "every pair over its torque"
        )
        outcome = PipelineOutcome(
            RunStatus.FINISHED, None, problem_inputs(screen.controller.spec), stages=(report,)
        )
        screen.query_one(SelectionPanel).show(outcome)
        await pilot.press("6", "b")
        await pilot.pause()
        messages = [n.message for n in app.notification_log]
        assert messages[-1] == (
            "No candidate to show or export. Selection ran and found no feasible design: "
            "every pair over its torque"
        )
        assert not any("has not run" in message for message in messages)


def test_numbers_in_fixed_notation_with_units() -> None:
    assert fixed(1053.2) == "1053" and fixed(179.4) == "179" and fixed(0.012345) == "0.0123"
    assert fixed_range(3.5, 6290.4) == "3.5 to 6290"
    assert signed_percent(-0.00001) == "0 %" and signed_percent(-0.0004, 1) == "0 %"
    assert signed_percent(0.253) == "+25 %" and signed_percent(math.nan) == "-"
    assert Check.MOTOR_VOLTAGE.unit == "V"
