"""Pilot tests of a run: real solves for the run itself (iterations, cancel, store, history,
responsiveness), a replayed real run for the views of its results, the fake runner for input
errors."""

from __future__ import annotations

import gc
import time
from collections.abc import Callable
from pathlib import Path

from textual.message import Message
from textual.widgets import DataTable, Input, Label, TabbedContent

from app.dialogs.error_dialog import ErrorDialog
from app.main import CodesignApp
from app.messages import RunFinished, RunIterated, RunStageChanged
from app.screens.main_screen import MainScreen
from app.widgets.results_panel import ResultsPanel, trajectory_sources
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


async def test_cancel_stores_the_run_as_cancelled(slow_session: Path) -> None:
    messages: list[Message] = []
    app = CodesignApp(slow_session)
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        # The first run of the 30-task shape builds its solver (as the latency test's, 60 s).
        await wait_for(
            pilot, lambda: bool(of_type(messages, RunIterated)), timeout=60, what="iterations"
        )
        await pilot.press("f6")
        await app.workers.wait_for_complete()
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        outcome = of_type(messages, RunFinished)[-1].outcome
        assert outcome.status is RunStatus.CANCELLED
        with open_store(store_path_for(slow_session)) as store:
            assert store.list_runs()[-1].status is RunStatus.CANCELLED
        assert main_screen(app).query_one("#run-start").disabled is False, "app keeps working"
        await pilot.press("2")
        assert main_screen(app).query_one("#tabs").active == "tasks"


async def test_keys_are_handled_within_100_ms_median_during_a_solve(slow_session: Path) -> None:
    """Time from a key press to the dispatch of the tab switch it causes, while solving.

    The median of 12 presses must stay under 100 ms; a single press may take longer when other
    processes load the (shared, 2-core) machine, so the worst is only held under 500 ms. The
    numbers are printed; `bench/bench_run_latency.py` measures them on a 50-task run.
    """
    stamped: list[tuple[float, Message]] = []
    app = CodesignApp(slow_session)

    def hook(message: Message) -> None:
        stamped.append((time.perf_counter(), message))

    def iterations() -> int:
        return sum(isinstance(m, RunIterated) for _, m in stamped)

    # One press once took 662 ms in a fresh-clone run of the whole suite (alone the same press
    # takes 20-30 ms). The suspect is a full garbage collection of the heap the earlier tests
    # left in this process, which the app does not have on its own: frozen, it is not
    # traversed again, and the bounds below measure the app.
    gc.collect()
    gc.freeze()
    try:
        delays, solving, still_iterating = await _press_tabs_while_solving(
            app, hook, stamped, iterations
        )
    finally:
        gc.unfreeze()
    print([round(1e3 * d) for d in delays])
    worst, median = max(delays), sorted(delays)[len(delays) // 2]
    print(
        f"\nkey-to-effect while solving: worst {1e3 * worst:.1f} ms, median "
        f"{1e3 * median:.1f} ms over {len(delays)} presses ({still_iterating} iterations)"
    )
    assert solving, "the solve finished before the measurement ended"
    assert median < 0.1
    assert worst < 0.5


async def _press_tabs_while_solving(
    app: CodesignApp,
    hook: Callable[[Message], None],
    stamped: list[tuple[float, Message]],
    iterations: Callable[[], int],
) -> tuple[list[float], bool, int]:
    """Start a run, press view keys while it iterates; (delays s, still solving, iterations)."""
    async with app.run_test(size=(120, 40), message_hook=hook) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, lambda: iterations() > 3, timeout=60, what="solve")
        delays = []
        for key, tab in [("2", "tasks"), ("4", "run"), ("5", "results"), ("4", "run")] * 3:
            mark = len(stamped)
            started = time.perf_counter()
            await pilot.press(key)
            await wait_for(
                pilot,
                lambda mark=mark, tab=tab: any(
                    isinstance(m, TabbedContent.TabActivated) and m.pane.id == tab
                    for _, m in stamped[mark:]
                ),
                timeout=10.0,
            )
            handled = next(
                t
                for t, m in stamped[mark:]
                if isinstance(m, TabbedContent.TabActivated) and m.pane.id == tab
            )
            delays.append(handled - started)
            await pilot.pause(0.1)
        solving = not any(isinstance(m, RunFinished) for _, m in stamped)
        still_iterating = iterations()
        await pilot.press("f6")
        await app.workers.wait_for_complete()
    return delays, solving, still_iterating


async def test_bad_input_at_run_time_shows_the_error_dialog(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("3")
        main_screen(app).query_one("#setting-mass_min", Input).value = "0.001"
        await pilot.pause()
        await pilot.press("f5")
        await wait_for(pilot, lambda: isinstance(app.screen, ErrorDialog), what="error dialog")
        assert "motor_mass_bounds" in app.screen.message
        assert app.screen.hint
        await pilot.press("enter")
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
