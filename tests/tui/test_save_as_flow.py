"""Save as takes the session's runs along: History keeps showing them under the new name."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import DataTable, Input, Static

from app.dialogs.path_dialog import PathDialog
from app.main import CodesignApp
from sessions import RunStatus, open_store, store_path_for
from sessions.controller import SessionController
from sessions.toml_io import load_session
from tests.tui.fake_runner import FakeRunner


def _store_one_run(session: Path) -> None:
    with open_store(store_path_for(session)) as store:
        run_id = store.start_run(session.read_text(), "arm3-quick")
        store.finish_run(run_id, RunStatus.FINISHED)


async def test_save_as_keeps_the_runs_in_history(quick_session: Path, tmp_path: Path) -> None:
    _store_one_run(quick_session)
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        await pilot.press("f2")
        assert isinstance(app.screen, PathDialog)
        target = tmp_path / "renamed.toml"
        app.screen.query_one("#path-input", Input).value = str(target)
        await pilot.press("enter")
        await pilot.pause()
        await pilot.press("7")
        screen = app.screen
        status = str(screen.query_one("#history-status", Static).render())
        assert status.startswith(f"1 run in {store_path_for(target)}  ")
        assert screen.query_one("#history-runs", DataTable).row_count == 1
        assert any("1 run copied to renamed.sqlite" in n.message for n in app.notification_log)
    with open_store(store_path_for(quick_session)) as store:
        assert len(store.list_runs()) == 1, "the old store is left as it was"


def test_save_as_over_a_session_with_its_own_store_keeps_both(
    quick_session: Path, tmp_path: Path
) -> None:
    _store_one_run(quick_session)
    other = tmp_path / "other.toml"
    other.write_text(quick_session.read_text())
    with open_store(store_path_for(other)):
        pass  # an empty store of its own
    controller = SessionController(load_session(quick_session), quick_session, runner=FakeRunner())
    controller.save(other)
    assert controller.save_note is not None and "already there" in controller.save_note
    with open_store(store_path_for(other)) as store:
        assert store.list_runs() == []
