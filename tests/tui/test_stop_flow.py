"""Cancel and quit stop a fatrop solve that would never converge, within 2 s (real solves); a
cancelled run is stored as cancelled and the app keeps working."""

from __future__ import annotations

import dataclasses
import multiprocessing
import time
from pathlib import Path

import pytest
from textual.message import Message

from app.dialogs.confirm_dialog import ConfirmDialog
from app.main import CodesignApp
from app.messages import RunFinished, RunIterated
from app.screens.main_screen import MainScreen
from sessions import RunStatus, load_session, open_store, save_session, store_path_for
from tests.tui.conftest import of_type, wait_for, write_session

STOP_WITHIN_S = 2.0


@pytest.fixture
def stuck_session(tmp_path: Path) -> Path:
    """Five tasks with tol = acceptable_tol = 1e-30: fatrop iterates until told to stop."""
    path = write_session(tmp_path, "stuck", tasks=5)
    spec = load_session(path)
    solver = dataclasses.replace(spec.solver, tol=1e-30, acceptable_tol=1e-30, max_iter=1000000)
    save_session(dataclasses.replace(spec, solver=solver), path)
    return path


def _iterations(messages: list[Message]) -> int:
    iterated = of_type(messages, RunIterated)
    return iterated[-1].log[-1].iteration if iterated else 0


async def test_cancel_stops_a_solve_that_cannot_converge(stuck_session: Path) -> None:
    messages: list[Message] = []
    app = CodesignApp(stuck_session)
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, lambda: _iterations(messages) >= 20, what="20 iterations")
        pressed = time.monotonic()
        await pilot.press("f6")
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        stopped_after = time.monotonic() - pressed
        outcome = of_type(messages, RunFinished)[-1].outcome
        assert outcome.status is RunStatus.CANCELLED
        assert outcome.codesign is not None and outcome.codesign.design is not None  # best kept
        assert stopped_after < STOP_WITHIN_S, f"cancel took {stopped_after:.2f} s"
        await app.workers.wait_for_complete()
        with open_store(store_path_for(stuck_session)) as store:
            assert store.list_runs()[-1].status is RunStatus.CANCELLED
        screen = app.screen_stack[1]
        assert isinstance(screen, MainScreen)
        assert screen.query_one("#run-start").disabled is False, "app keeps working"
        await pilot.press("2")
        assert screen.query_one("#tabs").active == "tasks"


async def test_quit_during_a_solve_ends_the_solver_process(stuck_session: Path) -> None:
    messages: list[Message] = []
    app = CodesignApp(stuck_session)
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, lambda: _iterations(messages) >= 20, what="20 iterations")
        assert multiprocessing.active_children(), "the run solves in a child process"
        await pilot.press("ctrl+q")  # quitting during a run asks first
        await wait_for(pilot, lambda: isinstance(app.screen, ConfirmDialog), what="the question")
        pressed = time.monotonic()
        await pilot.press("y")
    while multiprocessing.active_children() and time.monotonic() - pressed < 10.0:
        time.sleep(0.05)
    stopped_after = time.monotonic() - pressed
    assert not multiprocessing.active_children()
    assert stopped_after < STOP_WITHIN_S, f"quit left the solver running for {stopped_after:.2f} s"
