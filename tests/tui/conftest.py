"""Fixtures for the TUI tests: small real sessions in a temporary folder."""

from __future__ import annotations

import asyncio
import dataclasses
import fcntl
import os
import pickle
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from textual.message import Message
from textual.pilot import Pilot

from sessions import load_session, save_session, with_overrides
from sessions.runs.child import ChildProcessRunner
from sessions.runs.pipeline import PipelineEvent
from sessions.toml_io import DEFAULTS_DIR
from tests.tui.fake_runner import RecordedRun

QUICK = DEFAULTS_DIR / "quick.toml"


def write_session(
    folder: Path, name: str, *, tasks: int, points: int | None = None, method: str | None = None
) -> Path:
    """The bundled quick session with `tasks` tasks (and `points` points, and the co-design
    `method`), saved in `folder`."""
    spec = with_overrides(load_session(QUICK), tasks=tasks, points=points)
    if method is not None:
        spec = dataclasses.replace(
            spec, solver=dataclasses.replace(spec.solver, codesign_method=method)
        )
    path = folder / f"{name}.toml"
    save_session(spec, path)
    return path


@pytest.fixture
def quick_session(tmp_path: Path) -> Path:
    """Two tasks, 12 points: a co-design that takes about a second."""
    return write_session(tmp_path, "quick", tasks=2)


@pytest.fixture(scope="session")
def recorded_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    """A real run of every stage on one task, solved once (by the app's runner, so the outcome
    crossed the process boundary like the app's) for the tests that replay it.

    Under xdist the first worker to ask solves it and pickles it into the folder all workers of
    this pytest run share; the others load it (a run costs ~5 s of CPU). Each worker replays
    it from its own copy of the session file, so their apps' run stores stay apart."""
    own = tmp_path_factory.mktemp("recorded")
    shared = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        shared = shared.parent  # pytest-N/, the parent of every worker's popen-gwK/
    with (shared / "recorded-run.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        stored = shared / "recorded-run.pickle"
        if not stored.exists():
            folder = shared / "recorded-run"
            folder.mkdir(exist_ok=True)
            session = write_session(folder, "full", tasks=1)
            events: list[PipelineEvent] = []
            outcome = ChildProcessRunner().run_pipeline(
                load_session(session),
                store_path=None,
                skip=(),
                on_event=events.append,
                cancel=lambda: False,
            )
            stored.write_bytes(pickle.dumps((session.read_text(), tuple(events), outcome)))
        text, events_run, outcome_run = pickle.loads(stored.read_bytes())
    session = own / "full.toml"
    session.write_text(text)
    assert load_session(session) == outcome_run.inputs.spec, "the copy is the session run"
    return RecordedRun(session, events_run, outcome_run)


async def wait_for(
    pilot: Pilot, condition: Callable[[], bool], *, timeout: float = 30.0, what: str = ""
) -> None:
    """Let the app run until `condition()` holds (fails after `timeout` s)."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what or condition}")
        await pilot.pause(0.02)
        await asyncio.sleep(0)


def of_type(messages: list[Message], kind: type[Message]) -> list[Message]:
    """The messages of one type, in arrival order."""
    return [message for message in messages if isinstance(message, kind)]


@pytest.fixture(autouse=True)
def _own_preferences(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch):
    """Each test keeps its app preferences (the theme) out of the user's ~/.config."""
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path_factory.mktemp("config")))
