"""A selection with more catalogue designs than `selection.max_estimated` did not run: the
Selection tab, the stage row and the run log say so and why, never "no feasible design" (a real
co-design of 2 tasks x 12 points in the app's child process, then a selection that refuses)."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

from textual.widgets import RichLog, Static

from app.main import CodesignApp
from app.screens.main_screen import MainScreen
from sessions import load_session, save_session
from sessions.runs.pipeline import Stage
from tests.tui.conftest import wait_for


def _cap_designs(session: Path, max_estimated: int) -> None:
    spec = load_session(session)
    selection = dataclasses.replace(spec.selection, max_estimated=max_estimated)
    save_session(dataclasses.replace(spec, selection=selection), session)


async def test_too_many_designs_reads_not_run_at_80x24(quick_session: Path) -> None:
    _cap_designs(quick_session, 1)
    app = CodesignApp(quick_session)
    async with app.run_test(size=(80, 24)) as pilot:
        screen = app.screen
        assert isinstance(screen, MainScreen)
        screen.start_run(frozenset({Stage.COMPARE, Stage.SIMULATE, Stage.BOM}))
        await wait_for(pilot, lambda: not screen.controller.running, what="the run to end")
        await app.workers.wait_for_complete()
        await pilot.pause()
        row = screen.query_one("#stage-select")
        status = row.query_one(".stage-status")
        shown = " ".join(status.render_line(y).text.strip() for y in range(status.region.height))
        # the wall time reads 0.0s idle and 0.1s or more under load: its format, not its value
        assert re.fullmatch(r"not run: too many designs \d+\.\ds", shown), shown
        assert status.region.bottom <= 23 and status.region.height <= 3, status.region
        log = "\n".join(line.text for line in screen.query_one("#run-log", RichLog).lines)
        assert "Selection: not run in " in log and "raise selection.max_estimated to " in log
        await pilot.press("6")
        await pilot.pause()
        text = str(screen.query_one("#selection-status", Static).render())
        assert text.startswith("Selection not run: too many designs: "), text
        assert "above the limit of 1; none was re-optimised" in text
        assert "raise selection.max_estimated to " in text
        assert "no feasible" not in text
