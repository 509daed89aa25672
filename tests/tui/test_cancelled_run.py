"""A cancelled co-design says that its design is not an optimum (with its constraint
violation), live and reopened; opening a session shows its latest finished run and names the
unfinished runs after it (issue 27)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Collection
from pathlib import Path

import pytest
from textual.widgets import Static

from app.main import CodesignApp
from app.screens.main_screen import MainScreen
from codesign.ocp.results import SolveStatus
from sessions import RunStatus, SessionSpec, open_store, save_session, store_path_for
from sessions.runs.pipeline import EventCallback, PipelineOutcome, Stage
from sessions.runs.report import codesign_row
from sessions.toml_io import dump_session
from tests.tui.fake_runner import RecordedRun
from tests.tui.test_reopen_run import _store_recorded

VIOLATION = 2.6e-2
NOT_AN_OPTIMUM = "not an optimum (max constraint violation 2.6e-02)"


def _cancelled(recorded: RecordedRun) -> PipelineOutcome:
    """The recorded run as if cancelled during its co-design, 40 iterations in."""
    solve = recorded.outcome.codesign
    assert solve is not None
    solve = dataclasses.replace(
        solve, status=SolveStatus.CANCELLED, iterations=40, max_constraint_violation=VIOLATION
    )
    return PipelineOutcome(RunStatus.CANCELLED, None, recorded.outcome.inputs, codesign=solve)


@dataclasses.dataclass
class CancelledRunner:
    """Returns the recorded run cancelled in its co-design."""

    outcome: PipelineOutcome

    def run_pipeline(
        self,
        spec: SessionSpec,
        *,
        store_path: Path | None,
        skip: Collection[Stage],
        on_event: EventCallback,
        cancel: Callable[[], bool],
    ) -> PipelineOutcome:
        return self.outcome

    def run_study(self, *args: object, **kwargs: object) -> object:
        raise AssertionError("no studies here")


def _text(screen: MainScreen, selector: str) -> str:
    return str(screen.query_one(selector, Static).render())


def _messages(app: CodesignApp) -> list[str]:
    return [notification.message for notification in app.notification_log]


async def test_a_cancelled_run_says_its_design_is_not_an_optimum(
    tmp_path: Path, recorded_run: RecordedRun
) -> None:
    session = tmp_path / "cancelled.toml"
    save_session(recorded_run.outcome.inputs.spec, session)
    app = CodesignApp(session, runner=CancelledRunner(_cancelled(recorded_run)))  # type: ignore[arg-type]
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f5")
        await app.workers.wait_for_complete()
        await pilot.pause()
        screen = app.screen
        assert isinstance(screen, MainScreen)
        warnings = _text(screen, "#results-warnings")
        assert "! co-design cancelled after 40 iterations: its design is the point it" in warnings
        assert NOT_AN_OPTIMUM in warnings
        assert any(NOT_AN_OPTIMUM in message for message in _messages(app))


@pytest.fixture
def finished_then_cancelled(tmp_path: Path, recorded_run: RecordedRun) -> Path:
    """A session whose store holds run 1 finished, then run 2 cancelled in its co-design."""
    session = tmp_path / "stored.toml"
    save_session(recorded_run.outcome.inputs.spec, session)
    store = store_path_for(session)
    assert _store_recorded(store, recorded_run) == 1
    cancelled = _cancelled(recorded_run)
    assert cancelled.codesign is not None
    with open_store(store) as opened:
        run_id = opened.start_run(dump_session(cancelled.inputs.spec), cancelled.inputs.spec.name)
        summary = codesign_row(cancelled.inputs, cancelled.codesign)
        opened.finish_stage(run_id, "codesign", "cancelled", 1.0, 40, summary)
        opened.finish_run(run_id, "cancelled")
    return session


async def test_reopening_shows_the_latest_finished_run_and_offers_the_newer(
    finished_then_cancelled: Path,
) -> None:
    app = CodesignApp(finished_then_cancelled, runner=CancelledRunner(None))  # type: ignore[arg-type]
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        screen = app.screen
        assert isinstance(screen, MainScreen)
        assert _text(screen, "#results-banner").startswith("Stored run 1 of "), (
            "the latest finished run, not the cancelled one after it"
        )
        assert any(
            "latest finished; run 2 (cancelled) after it" in message for message in _messages(app)
        )
        await pilot.press("7", "enter")  # the newest run, 2, is listed first
        await pilot.pause()
        assert _text(screen, "#results-banner").startswith("Stored run 2 of ")
        assert NOT_AN_OPTIMUM in _text(screen, "#results-status")
