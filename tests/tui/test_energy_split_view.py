"""The Results tab's energy split: a mean row per case, then its tasks; totals are the energies."""

from __future__ import annotations

from textual.message import Message

from app.formatting import number
from app.main import CodesignApp
from app.messages import RunFinished
from app.screens.main_screen import MainScreen
from app.widgets.energy_split_table import EnergySplitTable
from tests.tui.conftest import of_type, wait_for
from tests.tui.fake_runner import RecordedRun, ReplayRunner


async def test_energy_split_rows_sum_to_each_energy(recorded_run: RecordedRun) -> None:
    messages: list[Message] = []
    app = CodesignApp(recorded_run.session, runner=ReplayRunner(recorded_run))
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        await app.workers.wait_for_complete()
        outcome = of_type(messages, RunFinished)[-1].outcome
        await pilot.press("5")
        screen = app.screen_stack[1]
        assert isinstance(screen, MainScreen)
        table = screen.query_one(EnergySplitTable)
        cases = outcome.comparison.cases
        tasks = len(outcome.inputs.tasks)
        assert table.row_count == len(cases) * (1 + tasks)
        row = 0
        for case in cases:
            cells = table.get_row_at(row)
            assert cells[0].endswith("(mean)")
            assert cells[-1] == number(case.mean_energy)
            for split, energy in zip(case.energy_splits, case.energy, strict=True):
                assert abs(split.total - energy) < 1e-12
            row += 1 + tasks
