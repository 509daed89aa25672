"""Say what is happening: the phase line from F5 on, an immediate cancel while the co-design's
solver is being built (real solves), and a log that shows the co-design only, in the columns
of the solver that ran it."""

from __future__ import annotations

import multiprocessing
import time
from pathlib import Path

import pytest
from textual.message import Message
from textual.widgets import RichLog

from app.main import CodesignApp
from app.messages import RunFinished, RunIterated, RunPhaseChanged
from app.widgets.phase_line import PhaseLine
from sessions import RunStatus, open_store, store_path_for
from tests.tui.conftest import of_type, wait_for, write_session
from tests.tui.fake_runner import FakeRunner, RecordedRun, ReplayRunner

CANCEL_WITHIN_S = 2.0


@pytest.fixture
def big_session(tmp_path: Path) -> Path:
    """20 tasks x 35 points on the monolithic chain: building its fatrop solver takes seconds
    (about 4 s on 2 busy cores), in one native call that cannot look at a cancel."""
    return write_session(tmp_path, "big", tasks=20, points=35, method="monolithic")


def _phases(messages: list[Message]) -> list[str]:
    return [m.event.description for m in of_type(messages, RunPhaseChanged)]


async def test_cancel_while_the_solver_is_built_is_immediate(big_session: Path) -> None:
    messages: list[Message] = []
    app = CodesignApp(big_session)
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        line = app.screen.query_one(PhaseLine)
        assert line.active, "F5 shows a phase at once"
        await wait_for(
            pilot,
            lambda: any("building or loading the fatrop solver" in p for p in _phases(messages)),
            timeout=60,
            what="the build phase",
        )
        await pilot.pause(0.3)  # well inside the build
        assert "building or loading the fatrop solver for 20 tasks x 35 points" in line.text
        assert not of_type(messages, RunIterated)
        pressed = time.monotonic()
        await pilot.press("f6")
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        took = time.monotonic() - pressed
        outcome = of_type(messages, RunFinished)[-1].outcome
        assert outcome.status is RunStatus.CANCELLED
        assert took < CANCEL_WITHIN_S, f"cancel took {took:.2f} s"
        print(f"\ncancel during the solver build: {1e3 * took:.0f} ms")
        assert not multiprocessing.active_children(), "the solver process is gone"
        with open_store(store_path_for(big_session)) as store:
            assert [run.status for run in store.list_runs()] == [RunStatus.CANCELLED]
        assert line.text == "Run cancelled"
        assert app.screen.query_one("#stage-codesign").status == "cancelled"


async def test_log_shows_the_codesign_in_fatrop_columns(recorded_run: RecordedRun) -> None:
    """The co-design's lines under one fatrop header (no dash columns); later stages add a
    line each, not their iterations, and the plot keeps the co-design. (The replayed real run
    of every stage: what is checked is how the log shows a real run's events; a real run
    through the app is tests/tui/test_run_flow.py.)"""
    messages: list[Message] = []
    app = CodesignApp(recorded_run.session, runner=ReplayRunner(recorded_run))
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="the run")
        await app.workers.wait_for_complete()
        await pilot.pause(0.3)
        lines = [strip.text for strip in app.screen.query_one("#run-log", RichLog).lines]
        headers = [i for i, text in enumerate(lines) if text.strip().startswith("iter")]
        assert len(headers) == 1, "one header: the co-design's"
        assert lines[headers[0] - 1] == "fatrop iterations"
        assert "violation" in lines[headers[0]] and "inf_du" not in lines[headers[0]]
        codesign_lines = [t for t in lines if t[:5].strip().isdigit()]
        iterations = of_type(messages, RunIterated)
        codesign_log = [m for m in iterations if m.stage.value == "codesign"][-1].log
        assert len(codesign_lines) == len(codesign_log), "only the co-design's iterations"
        assert not any(" - " in t for t in codesign_lines), "no dash columns"
        assert any(t.startswith("Table I cases: finished") for t in lines)
        plot = app.screen.query_one("#run-plot")
        assert plot.shown == "Co-design (fatrop): solver convergence"
        phases = _phases(messages)
        assert phases[-1] == "solving: fatrop stage chain"


async def test_f5_from_any_view_shows_the_run_at_once(quick_session: Path) -> None:
    """F5 on the Robot view opens the Run view, its phase line going and Cancel focused (the
    disabled Run button used to leave the focus behind, and the view switched back); so does
    F5 once the robot table has the focus (it kept the focus in its hidden tab and pulled the
    view back to Robot)."""
    runner = FakeRunner(hold=True)
    app = CodesignApp(quick_session, runner=runner)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        assert app.screen.query_one("#tabs").active == "robot"
        await pilot.press("f5")
        await pilot.pause(0.5)
        assert app.screen.query_one("#tabs").active == "run"
        assert app.screen.focused is app.screen.query_one("#run-cancel")
        assert app.screen.query_one(PhaseLine).active
        await pilot.press("f6")
        await app.workers.wait_for_complete()
        runner.started.clear()
        await pilot.press("1", "f5")
        await pilot.pause(0.3)
        assert runner.started.wait(10), "the second run started"
        assert app.screen.query_one("#tabs").active == "run"
        await pilot.press("f6")
        await app.workers.wait_for_complete()
