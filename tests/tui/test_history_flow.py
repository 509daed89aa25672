"""History: what each run was started with, one run's stored results, two runs compared
(real co-designs, stored by the pipeline in a real SQLite store)."""

from __future__ import annotations

from pathlib import Path

import pytest
from textual.widgets import DataTable, Label, Static

from app.main import CodesignApp
from sessions import load_session, open_store, store_path_for, with_overrides
from sessions.runs.pipeline import Stage, run_pipeline
from sessions.runs.run_records import run_settings
from tests.tui.fake_runner import FakeRunner

ONLY_CODESIGN = (Stage.COMPARE, Stage.SELECT, Stage.SIMULATE, Stage.BOM)


@pytest.fixture
def two_runs(quick_session: Path) -> Path:
    """The quick session (2 tasks, 12 points) co-designed at w_t 10 and then at w_t 100."""
    spec = load_session(quick_session)
    with open_store(store_path_for(quick_session)) as store:
        for w_t in (10.0, 100.0):
            outcome = run_pipeline(
                with_overrides(spec, w_t=w_t), store=store, skip=ONLY_CODESIGN, workers=1
            )
            assert outcome.codesign is not None and outcome.codesign.converged
    return quick_session


async def test_history_shows_settings_results_and_a_comparison(two_runs: Path) -> None:
    app = CodesignApp(two_runs, runner=FakeRunner())
    async with app.run_test(size=(160, 48)) as pilot:
        await pilot.pause()
        await pilot.press("7")
        screen = app.screen
        runs = screen.query_one("#history-runs", DataTable)
        assert runs.row_count == 2
        newest = runs.get_row_at(0)
        assert newest[3:7] == ["arm3", "2", "12", "100"], "robot, N_t, N_p, w_t"
        assert runs.get_row_at(1)[6] == "10"
        await pilot.press("enter")  # the runs list has the focus as the tab opens
        await pilot.pause()
        title = str(screen.query_one("#history-detail-title", Label).render())
        assert "arm3, N_t 2, N_p 12, w_t 100" in title
        summary = str(screen.query_one("#history-summary", Static).render())
        assert "Co-design: converged" in summary
        with open_store(store_path_for(two_runs)) as store:
            design = store.load_run(2, arrays=False).stage("codesign").summary["design"]
        first_joint = design[0]
        assert f"{first_joint['joint']}: motor {first_joint['motor_mass_kg']:.3g} kg" in summary
        assert "Tasks of the co-design:" in summary
        await pilot.press("7", "m", "down", "c")  # Enter showed the run in Results
        await pilot.pause()
        compared = screen.query_one("#history-compare", DataTable)
        rows = {row[0]: row for row in map(compared.get_row_at, range(compared.row_count))}
        assert rows["w_t, J/s"][1:] == ["100", "10", "-90.0 %"]
        assert rows["N_t"][1:] == ["2", "2", ""]
        assert f"{first_joint['joint']}: gear ratio" in rows


def test_settings_of_a_stored_text_the_parser_refuses() -> None:
    text = (
        '[robot]\nurdf = "/gone/my_arm.urdf"\n[tasks]\ngenerate = { count = 5 }\n'
        "[transcription]\npoints = 20\n[weights]\nw_t = 3.0\n"
    )
    settings = run_settings(text)
    assert (settings.robot, settings.tasks, settings.points, settings.w_t) == (
        "my_arm.urdf",
        5,
        20,
        3.0,
    )
    assert run_settings("not toml [").robot == "?"
