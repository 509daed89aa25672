"""The solver log is written only while it is on screen (each RichLog write that grows it
re-lays out the whole screen, per 0.2 s tick during a solve): lines that come while another
view is shown wait, and all show, in order, once the Run view is back."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import RichLog

from app.main import CodesignApp
from app.widgets.run_panel import RunPanel
from codesign.ocp.results import IterationReport
from sessions.runs.pipeline import Stage
from tests.tui.conftest import wait_for
from tests.tui.fake_runner import FakeRunner


def _report(k: int) -> IterationReport:
    return IterationReport(k, 30.0 - k, 1e-2 / (k + 1), 1e-3, 1e-4, 1.0, 0.02 * k)


async def test_log_lines_wait_off_screen_and_show_on_return(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("4")
        panel = app.screen.query_one(RunPanel)
        log = panel.query_one("#run-log", RichLog)
        panel._solver = "fatrop"
        reports = [_report(k) for k in range(5)]
        panel.iterated(Stage.CODESIGN, tuple(reports[:2]))
        await wait_for(pilot, lambda: len(log.lines) >= 3, what="the first lines")
        shown = len(log.lines)
        await pilot.press("2")
        panel.iterated(Stage.CODESIGN, tuple(reports))
        await pilot.pause(0.5)  # two ticks of the log
        assert len(log.lines) == shown, "nothing written while the Run view is hidden"
        await pilot.press("4")
        await wait_for(pilot, lambda: len(log.lines) == shown + 3, what="the waiting lines")
        texts = [line.text for line in log.lines]
        assert [text.split()[0] for text in texts[-5:]] == ["0", "1", "2", "3", "4"]
