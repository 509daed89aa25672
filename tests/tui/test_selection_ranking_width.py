"""The Selection ranking of a 6-joint arm fits 80 columns (issue 27): one column per joint
would need about 120, so the parts condense to what differs from rank 1, with a legend; at 160
columns every joint keeps its own column. The candidates are the top 8 of a real arm6 run (one
task, 8 points; part numbers from its ranking.csv) built from the bundled catalogue without
their solves (a real arm6 run takes 50-70 s here), so their costs read "nan"."""

from __future__ import annotations

from pathlib import Path

import pytest
from textual.widgets import DataTable, Static

from app.main import CodesignApp
from app.widgets.selection_panel import SelectionPanel
from catalogues.loading import load_catalogue
from codesign.model.actuation import discrete_actuator
from codesign.selection.candidates import Candidate, SelectionResult
from codesign.selection.options import JointParts
from sessions import RunStatus, load_session, save_session, with_overrides
from sessions.runs.inputs import problem_inputs
from sessions.runs.pipeline import PipelineOutcome, Stage, StageReport, StageStatus
from sessions.toml_io import DEFAULTS_DIR
from tests.tui.fake_runner import FakeRunner

RANKED = """\
597974/223081 597974/223089 597974/223080 339281/260551 339287/203117 339281/260551
597974/223081 597974/223089 597974/223080 339287/260551 339287/203117 339281/260551
597974/223081 597974/223089 597974/223080 339281/260551 339287/203117 339287/260551
597974/223081 597974/223087 597974/223080 339281/260551 339287/203117 339281/260551
597974/223081 597974/223089 597974/223080 339281/260551 339287/203118 339281/260551
597974/223081 597974/223089 597974/223080 339287/260551 339287/203117 339287/260551
597974/223081 597974/223089 597974/223080 339287/260551 339287/203118 339281/260551
597974/223081 597974/223087 597974/223080 339287/260551 339287/203117 339281/260551"""


def _outcome(session: Path) -> PipelineOutcome:
    catalogue = load_catalogue()
    candidates = []
    for rank, line in enumerate(RANKED.splitlines(), start=1):
        pairs = [pair.split("/") for pair in line.split()]
        parts = tuple(
            JointParts(j, catalogue.motor(m), catalogue.gearhead(g))
            for j, (m, g) in enumerate(pairs)
        )
        reasons = ("wrist_roll: peak motor torque 0.1 N·m over",) if rank == 2 else ()
        actuators = tuple(discrete_actuator(p.motor, p.gearhead) for p in parts)
        candidates.append(Candidate(rank, parts, actuators, reoptimised_under_ratings=reasons))
    selection = SelectionResult(tuple(candidates), (), (), (), 0.1)
    report = StageReport(Stage.SELECT, StageStatus.FINISHED, 0, 0.1)
    inputs = problem_inputs(load_session(session))
    return PipelineOutcome(RunStatus.FINISHED, 1, inputs, selection=selection, stages=(report,))


@pytest.fixture
def arm6_session(tmp_path: Path) -> Path:
    path = tmp_path / "arm6.toml"
    save_session(with_overrides(load_session(DEFAULTS_DIR / "arm6_paper.toml"), tasks=1), path)
    return path


@pytest.mark.parametrize("size", [(80, 24), (160, 48)])
async def test_a_six_joint_ranking_fits_the_width(
    arm6_session: Path, size: tuple[int, int]
) -> None:
    outcome = _outcome(arm6_session)
    joints = list(outcome.inputs.robot.joint_names)
    assert len(joints) == 6
    app = CodesignApp(arm6_session, runner=FakeRunner())
    async with app.run_test(size=size) as pilot:
        await pilot.press("6")
        panel = app.screen.query_one(SelectionPanel)
        panel.show(outcome)
        await pilot.pause()
        await pilot.pause()
        ranking = panel.query_one("#selection-ranking", DataTable)
        labels = [str(column.label) for column in ranking.columns.values()]
        rows = [[str(c) for c in ranking.get_row_at(i)] for i in range(ranking.row_count)]
        assert ranking.virtual_size.width <= ranking.scrollable_content_region.width, (
            f"the ranking scrolls sideways: {ranking.virtual_size.width} columns in "
            f"{ranking.scrollable_content_region.width}: {labels}"
        )
        rated = labels.index("Rated")
        assert [row[rated] for row in rows[:3]] == ["-", "1", "-"], "re-optimised pairs"
        legend = panel.query_one("#selection-ranking-legend", Static)
        if size[0] == 80:
            assert labels == ["Rank", "Cost", "Δ rank 1", "Rated", "Parts vs rank 1"]
            assert [row[4] for row in rows] == [
                "-",
                "J4 m339287",
                "J6 m339287",
                "J2 g223087",
                "J5 g203118",
                "J4 m339287, J6 m339287",
                "J4 m339287, J5 g203118",
                "J2 g223087, J4 m339287",
            ]
            assert legend.display and "J4 wrist_roll" in str(legend.render())
        else:
            assert labels == ["Rank", "Cost", "Δ rank 1", *joints, "Rated"]
            assert rows[1][6] == "339287/260551" and not legend.display
