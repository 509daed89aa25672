"""160 columns used (issue 27): the Run view puts the solver log beside the convergence plot and
the Results view its tables beside the torque-speed plot; at 80 columns both stack."""

from __future__ import annotations

from pathlib import Path

import pytest
from textual.geometry import Region

from app.main import CodesignApp
from tests.tui.fake_runner import FakeRunner


def _beside(left: Region, right: Region) -> bool:
    """`right` starts right of `left` and they share rows."""
    return right.x >= left.right and left.y < right.bottom and right.y < left.bottom


@pytest.mark.parametrize("size", [(160, 48), (80, 24)])
async def test_run_and_results_side_by_side_at_160_columns(
    quick_session: Path, size: tuple[int, int]
) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    wide = size[0] >= 150
    async with app.run_test(size=size) as pilot:
        await pilot.press("4")
        await pilot.pause()
        log, plot = (app.screen.query_one(s).region for s in ("#run-log", "#run-plot"))
        assert _beside(log, plot) is wide, (log, plot)
        if wide:
            assert log.height >= 30 and plot.width >= 60, "each takes the whole height, half width"
        else:
            assert plot.y >= log.bottom, "stacked at 80 columns"
        await pilot.press("5")
        await pilot.pause()
        tables, plots = (
            app.screen.query_one(s).region for s in ("#results-design", "#results-plot")
        )
        assert _beside(tables, plots) is wide, (tables, plots)
