"""Pilot tests of a run: real solves for the run itself (iterations, store, history; a cancel is
in tests/tui/test_stop_flow.py), a replayed real run for the views of its results, the fake
runner for input errors. How fast the app answers keys during a solve is a benchmark,
`bench/bench_run_latency.py`."""

from __future__ import annotations

from pathlib import Path

from textual.message import Message
from textual.widgets import DataTable, Input, Label

from app.dialogs.error_dialog import ErrorDialog
from app.main import CodesignApp
from app.messages import RunFinished, RunIterated, RunStageChanged
from app.screens.main_screen import MainScreen
from app.widgets.results_panel import ResultsPanel, trajectory_sources
from app.widgets.settings_panel import SettingsPanel
from sessions import RunStatus, open_store, store_path_for
from sessions.runs.pipeline import Stage
from tests.tui.conftest import of_type, wait_for
from tests.tui.fake_runner import FakeRunner, RecordedRun, ReplayRunner


def main_screen(app: CodesignApp) -> MainScreen:
    screen = app.screen_stack[1]
    assert isinstance(screen, MainScreen)
    return screen


async def test_run_shows_iterations_results_and_history(quick_session: Path) -> None:
    messages: list[Message] = []
    app = CodesignApp(quick_session)
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("4", "shift+tab", "space")  # untick "Table I cases"
        screen = main_screen(app)
        assert Stage.COMPARE in screen.query_one("#run-panel").skip
        await pilot.press("f5")
        await app.workers.wait_for_complete()
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        iterated = of_type(messages, RunIterated)
        assert iterated, "iteration messages must reach the UI while the solve runs"
        assert iterated[-1].log[-1].iteration > 5
        started = [m.event.stage for m in of_type(messages, RunStageChanged)]
        assert Stage.COMPARE not in started
        outcome = of_type(messages, RunFinished)[-1].outcome
        assert outcome.status is RunStatus.FINISHED and outcome.codesign.converged
        assert screen.query_one("#results-design", DataTable).row_count == 3
        assert screen.query_one("#results-tasks", DataTable).row_count == 3  # 2 tasks + mean
        with open_store(store_path_for(quick_session)) as store:
            runs = store.list_runs()
            stored_stages = store.load_run(runs[0].run_id, arrays=False).stages
        assert [run.status for run in runs] == [RunStatus.FINISHED]
        await pilot.press("7")
        history = screen.query_one("#history-runs", DataTable)
        assert history.row_count == 1
        await pilot.press("enter")
        await pilot.pause()
        assert screen.query_one("#history-stages", DataTable).row_count == len(stored_stages)
        await pilot.press("5", "right_square_bracket", "v")  # next joint, next source
        assert screen.query_one("#results-panel").joint == 1


async def test_a_mass_below_the_fits_is_refused_at_the_field_and_blocks_the_run(
    quick_session: Path,
) -> None:
    """Below the fitted motor-mass range the field refuses it (the engine would at run time);
    F5 then starts nothing and says which field. A bad input that only the run finds opens
    the error dialog: tests/tui/test_out_of_reach_flow.py."""
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("3")
        main_screen(app).query_one("#setting-mass_min", Input).value = "0.001"
        await pilot.pause()
        await pilot.press("f5")
        await pilot.pause()
        panel = main_screen(app).query_one(SettingsPanel)
        assert panel.refused, "the field refuses a mass below the fits"
        assert not main_screen(app).controller.running
        assert not isinstance(app.screen, ErrorDialog)
        assert main_screen(app).query_one("#run-start").disabled is False


async def test_step_through_the_ranking_and_export_a_bom(
    recorded_run: RecordedRun, tmp_path: Path
) -> None:
    messages: list[Message] = []
    app = CodesignApp(recorded_run.session, runner=ReplayRunner(recorded_run))
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        await app.workers.wait_for_complete()
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        outcome = of_type(messages, RunFinished)[-1].outcome
        selection = outcome.selection
        assert selection is not None and selection.candidates, "the run must rank catalogue parts"
        panel = main_screen(app).query_one("#selection-panel")
        await pilot.press("6", "n")
        assert panel.index == min(1, len(selection.candidates) - 1)
        await pilot.press("p")
        assert panel.index == 0
        bom = tmp_path / "bom.csv"
        panel.export_to(bom)
        assert bom.is_file() and selection.candidates[0].parts[0].motor.part_number in (
            bom.read_text()
        )


async def test_results_plot_switches_between_every_solve(recorded_run: RecordedRun) -> None:
    """A full run (all stages, one task): the torque-speed plot offers baseline, baseline + TO,
    co-design and the selected parts, each with the isolines of its own actuators."""
    messages: list[Message] = []
    app = CodesignApp(recorded_run.session, runner=ReplayRunner(recorded_run))
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        await app.workers.wait_for_complete()
        outcome = of_type(messages, RunFinished)[-1].outcome
        assert all(case.solves for case in outcome.comparison.cases), "solves crossed over"
        await pilot.press("5")
        panel = main_screen(app).query_one(ResultsPanel)
        expected = ("baseline", "baseline + TO", "co-design", "selected parts")
        assert outcome.selection is not None and outcome.selection.candidates
        assert panel.source_labels == expected
        sources = trajectory_sources(outcome)
        winner = outcome.selection.candidates[0]
        assert sources["selected parts"].motor_constants == tuple(
            float(a.motor_constant) for a in winner.actuators
        )
        assert sources["baseline"].motor_constants != sources["co-design"].motor_constants
        title = panel.query_one("#results-plot-title", Label)
        assert panel.source_label == "co-design", "the plot opens on the co-design"
        seen = []
        for _ in expected:
            seen.append(panel.source_label)
            assert f", {panel.source_label}  (" in str(title.render())
            await pilot.press("v")
        assert tuple(seen) == ("co-design", "selected parts", "baseline", "baseline + TO")
        assert panel.source_label == "co-design", "v wraps around"
