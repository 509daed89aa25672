"""Selection as master and detail (issue 27): a table of every rank with its total cost, the
difference to rank 1 and the parts per joint; the detail of the highlighted rank below it
(its parts and margins, the tightest marked per joint); at 80x24 the margins fit the width and
stepping keeps the ranking in view."""

from __future__ import annotations

import pytest
from textual.widgets import DataTable, Static

from app.main import CodesignApp
from app.widgets.selection_panel import SelectionPanel
from codesign.numbers import fixed
from tests.tui.fake_runner import FakeRunner, RecordedRun


def _rows(table: DataTable) -> list[list[str]]:
    return [[str(cell) for cell in table.get_row_at(i)] for i in range(table.row_count)]


@pytest.mark.parametrize("size", [(80, 24), (160, 48)])
async def test_ranking_table_and_detail_of_the_highlighted_rank(
    recorded_run: RecordedRun, size: tuple[int, int]
) -> None:
    outcome = recorded_run.outcome
    selection = outcome.selection
    assert selection is not None and len(selection.candidates) >= 2
    app = CodesignApp(recorded_run.session, runner=FakeRunner())
    async with app.run_test(size=size) as pilot:
        await pilot.press("6")
        panel = app.screen.query_one(SelectionPanel)
        panel.show(outcome)
        await pilot.pause()
        await pilot.pause()
        ranking = panel.query_one("#selection-ranking", DataTable)
        labels = [str(column.label) for column in ranking.columns.values()]
        joints = list(outcome.inputs.robot.joint_names)
        assert labels[:3] == ["Rank", "Cost", "Δ rank 1"] and labels[3:6] == joints
        rows = _rows(ranking)
        assert len(rows) == len(selection.candidates)
        first, second = selection.candidates[0], selection.candidates[1]
        assert rows[0][:3] == ["1", f"{first.total_cost:.4g}", "-"]
        assert rows[1][2] == f"+{fixed(second.total_cost - first.total_cost)}", rows[1]
        if len(joints) <= 3:
            assert ranking.virtual_size.width <= panel.region.width, "the ranking fits"
        parts = first.parts[0]
        assert rows[0][3] == f"{parts.motor.part_number}/{parts.gearhead.part_number}"
        ranking.focus()
        await pilot.press("down")
        await pilot.pause()
        assert panel.shown is second, "the highlighted row is the detail shown"
        detail = str(panel.query_one("#selection-detail-title", Static).render())
        assert detail.startswith(f"Rank {second.rank}: Active limits")
        await pilot.press("n")
        await pilot.pause()
        assert ranking.cursor_row == 2 % len(rows), "n moves the highlight"
        assert ranking.region.y >= panel.region.y, "the ranking stays in view"
        margins = panel.query_one("#margins-table", DataTable)
        assert [str(c.label) for c in margins.columns.values()] == [
            "Joint", "Check", "Margin", "Asked of limit",
        ]  # fmt: skip
        margin_rows = _rows(margins)
        assert sum("◀" in row[2] for row in margin_rows) == len(joints)
        assert not any("e+0" in row[3] for row in margin_rows), "fixed notation"
        assert margins.virtual_size.width <= panel.region.width, "the margins fit the width"
        assert margins.max_scroll_y == 0, "every joint's margins in the view, no inner scroll"
