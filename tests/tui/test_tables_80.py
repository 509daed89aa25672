"""Tables that scrolled sideways at 80x24 fit 80 columns: the Results energy split, the Robot
tab's joints and the Studies table's design (FINDINGS 1-3 of the 80x24 walk-through)."""

from __future__ import annotations

from pathlib import Path

import pytest
from textual.widgets import DataTable

from app.main import CodesignApp
from app.widgets.energy_split_table import EnergySplitTable
from app.widgets.results_panel import ResultsPanel
from app.widgets.studies_panel import StudiesPanel
from sessions import save_session
from sessions.runs.studies import StudyKind, StudyPoint, StudyResult
from sessions.toml_io import DEFAULTS_DIR, session_from_text
from tests.tui.fake_runner import FakeRunner, RecordedRun


async def test_energy_split_table_fits_80_columns(recorded_run: RecordedRun) -> None:
    """It was 8 columns over: "Viscous, J" ... "Total, J" sat behind a horizontal scroll."""
    app = CodesignApp(recorded_run.session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("5")
        panel = app.screen.query_one(ResultsPanel)
        panel.show(recorded_run.outcome)
        await pilot.pause()
        table = panel.query_one(EnergySplitTable)
        assert table.row_count > 0
        assert table.max_scroll_x == 0, f"energy split is {table.virtual_size.width} wide"
        assert table.region.right <= 80
        headers = [column.label.plain for column in table.columns.values()]
        assert headers == ["Case / task", "Copper", "Gear", "Visc.", "Mech.", "Brake", "Total"]
        legend = str(panel.query_one("#results-energy-legend").render())
        for short in ("Gear: gear and Coulomb loss", "Brake: braking power not credited"):
            assert short in legend


def _arm6_session(tmp_path: Path) -> Path:
    text = (DEFAULTS_DIR / "quick.toml").read_text().replace('urdf = "arm3"', 'urdf = "arm6"')
    session = tmp_path / "arm6.toml"
    save_session(session_from_text(text, "arm6"), session)
    return session


@pytest.mark.parametrize("robot", ["arm3", "arm6"])
async def test_robot_joint_table_fits_80_columns(
    robot: str, quick_session: Path, tmp_path: Path
) -> None:
    """The actuator frame column was cut ("shoulder_pitch_ac"): the table was 97 wide."""
    session = quick_session if robot == "arm3" else _arm6_session(tmp_path)
    app = CodesignApp(session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("1")
        await pilot.pause()
        table = app.screen.query_one("#robot-joints", DataTable)
        assert table.row_count == (3 if robot == "arm3" else 6)
        assert table.max_scroll_x == 0, f"joint table is {table.virtual_size.width} wide"
        assert table.region.right <= 80
        frame = str(table.get_row_at(1)[3])
        assert frame.split("\n")[0] == "shoulder_pitch_actuator", frame
        lines = "\n".join(table.render_line(y).text for y in range(table.region.height))
        assert "shoulder_pitch_actuator" in lines, lines


async def test_studies_table_fits_80_columns(quick_session: Path) -> None:
    """The design cell of three joints side by side was cut ("0.1/10.4  0."): one joint a
    line, the whole table inside 80 columns."""
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("8")
        panel = app.screen.query_one(StudiesPanel)
        points = tuple(
            StudyPoint(value, "converged", 250, 0.4, (0.123, 1.0, 0.456), (10.4, 3.83, 100.0),
                       14.97, 0.2673, 41.7, reused=value == 100.0)
            for value in (1.0, 100.0)
        )  # fmt: skip
        names = ("base_yaw", "shoulder_pitch", "elbow_pitch")
        panel.finished(StudyResult(StudyKind.W_T, names, points, 3))
        await pilot.pause()
        table = app.screen.query_one("#studies-table", DataTable)
        assert table.row_count == 2
        assert table.max_scroll_x == 0, f"studies table is {table.virtual_size.width} wide"
        assert table.region.right <= 80
        assert str(table.get_row_at(0)[-1]).split("\n") == ["0.123/10.4", "1/3.83", "0.456/100"]
        assert str(table.get_row_at(1)[1]) == "converged\nreused"
