"""A decomposed co-design shows, within each outer iteration, how many of its tasks are solved
(a real run in the app's solver process)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from textual.message import Message

from app.main import CodesignApp
from app.messages import RunFinished
from app.widgets.phase_line import PhaseLine
from tests.tui.conftest import of_type, write_session

pytestmark = pytest.mark.numerical

COUNT = re.compile(r"outer iteration (\d+): (\d+)/(\d+) tasks solved")


def counted(shown: list[str]) -> list[tuple[int, ...]]:
    """(iteration, done, total) of each task count among the texts the phase line was given."""
    counts = [found for found in map(COUNT.search, shown) if found]
    return [tuple(int(group) for group in found.groups()) for found in counts]


async def test_the_phase_line_counts_the_tasks_of_each_outer_iteration(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Every text the phase line is given is recorded (the real method still runs): a warm outer
    # iteration of 6 small tasks can pass between two polls of the screen under CI load, so
    # polling what is on screen would miss iterations that were shown.
    shown: list[str] = []
    original = PhaseLine.detail

    def recording(self: PhaseLine, text: str, **kwargs: object) -> None:
        shown.append(text)
        original(self, text, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(PhaseLine, "detail", recording)
    session = write_session(tmp_path, "decomposed", tasks=6, points=12, method="decomposed")
    messages: list[Message] = []
    app = CodesignApp(session)
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        for _ in range(3000):  # at most about a minute
            if len({iteration for iteration, _, _ in counted(shown)}) >= 3:
                break  # two whole iterations counted: enough, F6 ends the rest of the run
            if of_type(messages, RunFinished):
                break
            await pilot.pause(0.02)
        await pilot.press("f6")
    seen = counted(shown)
    assert seen, "no task count shown during the co-design"
    assert all(total == 6 and 0 <= done <= 6 for _, done, total in seen)
    assert len({iteration for iteration, _, _ in seen}) >= 2, "the count follows the iterations"
    assert any(done == total for _, done, total in seen), "the count reaches all tasks"
