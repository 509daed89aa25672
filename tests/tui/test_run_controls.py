"""Pilot tests of what the app does around a run and a study, on a fake runner that holds
until cancelled (no solve: what is tested is the screen and its controller)."""

from __future__ import annotations

import asyncio
from pathlib import Path

from textual.message import Message

from app.main import CodesignApp
from app.messages import RunFinished, RunStageChanged, StudyFinished
from app.screens.main_screen import MainScreen
from sessions import RunStatus
from sessions.runs.pipeline import Stage
from tests.tui.conftest import of_type, wait_for
from tests.tui.fake_runner import FakeRunner


def main_screen(app: CodesignApp) -> MainScreen:
    screen = app.screen_stack[1]
    assert isinstance(screen, MainScreen)
    return screen


def notices(app: CodesignApp) -> list[str]:
    return [notification.message for notification in app.notification_log]


async def test_a_second_run_waits_and_edits_do_not_reach_the_running_one(
    quick_session: Path,
) -> None:
    runner = FakeRunner(hold=True)
    messages: list[Message] = []
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, runner.started.is_set, what="the run to start")
        screen = main_screen(app)
        assert screen.query_one("#run-start").disabled, "Run is off while a run goes on"
        await pilot.press("f5")
        await pilot.pause()
        assert len(runner.runs) == 1
        assert any("already going on" in notice for notice in notices(app))
        await pilot.press("2", "c")  # duplicate a task while the run goes on
        assert screen.controller.spec.tasks.count == 3
        assert runner.runs[0].tasks.count == 2, "the run keeps the session it started with"
        await pilot.press("f6")
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        await app.workers.wait_for_complete()
        await pilot.pause()
        assert of_type(messages, RunFinished)[-1].outcome.status is RunStatus.CANCELLED
        assert "Run cancelled" in notices(app)
        assert not screen.controller.running
        assert screen.query_one("#run-start").disabled is False
        assert screen.query_one("#stage-codesign").status.startswith("cancelled")
        assert screen.query_one("#stage-bom").status == "not run"


async def test_a_finished_run_reports_each_stage(quick_session: Path) -> None:
    messages: list[Message] = []
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("4", "shift+tab", "space", "f5")  # untick "Table I cases"
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        await app.workers.wait_for_complete()
        await pilot.pause()
        started = [m.event.stage for m in of_type(messages, RunStageChanged)][::2]
        assert started == [Stage.CODESIGN, Stage.SELECT, Stage.SIMULATE, Stage.BOM]
        screen = main_screen(app)
        assert screen.query_one("#stage-compare").status == "skipped"
        assert screen.query_one("#stage-bom").status.startswith("finished")
        assert "Run finished" in notices(app)


async def test_nothing_to_cancel_says_so(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("f6")
        await pilot.pause()
        assert "Nothing is running" in notices(app)


async def test_a_study_can_be_cancelled(quick_session: Path) -> None:
    runner = FakeRunner(hold=True)
    messages: list[Message] = []
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("8")
        await pilot.click("#studies-run")
        await wait_for(pilot, runner.started.is_set, what="the study to start")
        screen = main_screen(app)
        assert screen.controller.studying
        assert screen.query_one("#studies-run").disabled
        await pilot.press("c")
        await wait_for(pilot, lambda: bool(of_type(messages, StudyFinished)), what="study end")
        await app.workers.wait_for_complete()
        await asyncio.sleep(0)
        await pilot.pause()
        assert not screen.controller.studying
        assert screen.query_one("#studies-run").disabled is False
        assert runner.studies[0][1].value == "wt"


async def test_a_long_stage_status_reads_whole_at_80x24(quick_session: Path) -> None:
    """ "no_feasible_design 7.8s" was cut to "no_feasible_des": the status is in words and
    wraps inside its row."""
    from sessions.runs.pipeline import StageStatus

    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("4")
        screen = main_screen(app)
        row = screen.query_one("#stage-select")
        row.finish(StageStatus.NO_FEASIBLE_DESIGN, 7.8)
        await pilot.pause()
        status = row.query_one(".stage-status")
        shown = " ".join(status.render_line(y).text.strip() for y in range(status.region.height))
        assert shown == "no feasible design 7.8s", shown
        assert status.region.right <= 80 and status.region.bottom <= 23, status.region


async def test_the_convergence_legend_sits_under_the_chart(quick_session: Path) -> None:
    """plotext wrote "objective", "inf_pr", "inf_du" over the first iterations' lines."""
    from app.widgets.convergence_plot import ConvergencePlot
    from codesign.ocp.results import IterationReport

    log = [
        IterationReport(k, 10.0 / (k + 1), 10.0**-k, 10.0**-k, 0.1, 1.0, 0.1 * k) for k in range(30)
    ]
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("4")
        screen = main_screen(app)
        plot = screen.query_one("#run-plot", ConvergencePlot)
        plot.show_log("Co-design (fatrop)", log)
        await pilot.pause()
        drawn = str(plot.render())
        assert not any(label in drawn for label in ("objective", "inf_pr", "inf_du"))
        legend = screen.query_one("#run-plot-legend")
        assert str(legend.render()).split() == ["━━", "objective", "━━", "inf_pr", "━━", "inf_du"]
        assert legend.region.y >= plot.region.bottom and legend.region.bottom <= 23
