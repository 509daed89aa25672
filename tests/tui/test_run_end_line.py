"""The run log's last line: "Run finished" for a clean run; the stages that ended otherwise
named (a selection that found nothing read the same as one that found a winner)."""

from __future__ import annotations

from textual.app import App, ComposeResult
from textual.widgets import RichLog

from app.widgets.run_panel import RunPanel
from sessions.runs.pipeline import Stage, StageFinished, StageStarted, StageStatus


class PanelApp(App[None]):
    def compose(self) -> ComposeResult:
        yield RunPanel()


def _last_line(app: App[None]) -> str:
    return app.query_one("#run-log", RichLog).lines[-1].text


async def _run(ends: dict[Stage, StageStatus]) -> str:
    app = PanelApp()
    async with app.run_test(size=(120, 40)) as pilot:
        panel = app.query_one(RunPanel)
        panel.begin(frozenset(), "end line")
        for stage, status in ends.items():
            panel.stage_started(StageStarted(stage).stage)
            panel.stage_finished(StageFinished(stage, status, 1.0))
        panel.finished("finished")
        await pilot.pause()
        return _last_line(app)


async def test_a_clean_run_ends_with_run_finished() -> None:
    assert await _run(dict.fromkeys(Stage, StageStatus.FINISHED)) == "Run finished"


async def test_a_selection_that_found_nothing_is_named_in_the_last_line() -> None:
    ends = {
        Stage.CODESIGN: StageStatus.FINISHED,
        Stage.COMPARE: StageStatus.FINISHED,
        Stage.SELECT: StageStatus.NO_FEASIBLE_DESIGN,
        Stage.SIMULATE: StageStatus.SKIPPED,
        Stage.BOM: StageStatus.SKIPPED,
    }
    line = await _run(ends)
    assert line.startswith("Run finished (")
    assert "no feasible design" in line and "skipped" in line, line
