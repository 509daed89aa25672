"""The run log names the solver each iteration report says made it: a fatrop failure solved
again with IPOPT gets its own line and IPOPT's columns, a new start of the same solver only a
new header."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import RichLog

from app.main import CodesignApp
from app.widgets.run_panel import RunPanel
from codesign.ocp.results import IterationReport
from sessions.runs.pipeline import Stage
from tests.tui.conftest import wait_for
from tests.tui.fake_runner import FakeRunner

FALLBACK = "fatrop failed; solving again with IPOPT"


def _report(k: int, solver: str) -> IterationReport:
    return IterationReport(k, 30.0 - k, 1e-2 / (k + 1), 1e-3, 1e-4, 1.0, 0.02 * k, solver)


async def test_the_log_follows_the_solver_the_reports_name(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("4")
        panel = app.screen.query_one(RunPanel)
        log = panel.query_one("#run-log", RichLog)
        panel._solver = "fatrop"
        # a second start of fatrop numbers afresh: a new header, no fallback
        fatrop = [_report(k, "fatrop") for k in (0, 1, 2, 0, 1)]
        # IPOPT's numbering need not go back for the log to see the solver change
        reports = (*fatrop, *(_report(k, "ipopt") for k in (2, 3)))
        panel.iterated(Stage.CODESIGN, reports)
        await wait_for(pilot, lambda: any("alpha_pr" in line.text for line in log.lines))
        texts = [line.text for line in log.lines]
        assert texts.count(FALLBACK) == 1
        assert sum("fatrop iterations" in text for text in texts) == 2
        after = texts[texts.index(FALLBACK) + 1 :]
        assert "IPOPT" in after[0] and "alpha_pr" in after[1]
        assert [text.split()[0] for text in after[2:]] == ["2", "3"]
        assert panel._solver == "ipopt"
