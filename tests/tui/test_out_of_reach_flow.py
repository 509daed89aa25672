"""Pilot test: a robot the catalogue cannot drive is refused at run start, in a dialog."""

from __future__ import annotations

import time
from pathlib import Path

from textual.message import Message

from app.dialogs.error_dialog import ErrorDialog
from app.main import CodesignApp
from app.messages import RunStageChanged
from app.screens.main_screen import MainScreen
from app.widgets.phase_line import PhaseLine
from app.widgets.run_panel import RunPanel
from sessions.runs.child import ChildProcessRunner
from sessions.runs.pipeline import Stage
from tests.tui.conftest import of_type, wait_for
from tests.unit.test_reach import ur5_session


async def test_the_ur5_run_is_refused_with_the_out_of_reach_joints(tmp_path: Path) -> None:
    """The real runner (a child process) checks the catalogue before building anything."""
    messages: list[Message] = []
    app = CodesignApp(ur5_session(tmp_path), runner=ChildProcessRunner())
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        screen = app.screen_stack[1]
        assert isinstance(screen, MainScreen)
        started = time.perf_counter()
        await pilot.press("f5")
        await wait_for(pilot, lambda: isinstance(app.screen, ErrorDialog), what="error dialog")
        elapsed = time.perf_counter() - started
        dialog = app.screen
        assert isinstance(dialog, ErrorDialog)
        assert dialog.title_text == "The run was not started", dialog.message
        assert dialog.message.startswith("ur5: 1 joint out of reach of the catalogue")
        assert "shoulder_lift_joint needs" in dialog.message
        assert "(catalogue.extra_files, " in dialog.hint and "load_catalogue" not in dialog.hint
        assert elapsed < 30.0, f"the dialog took {elapsed:.1f} s"
        print(f"out-of-reach dialog after {elapsed:.2f} s")
        await pilot.press("enter")
        await pilot.pause()
        assert not screen.controller.running
        phase = screen.query_one(PhaseLine)
        assert not phase.active, "the phase line stops counting"
        assert phase.text.startswith("Run not started"), phase.text
        rows = [screen.query_one(RunPanel).stage_row(stage) for stage in Stage]
        assert [row.status for row in rows] == ["not run"] * len(rows), "no stage left waiting"
    assert of_type(messages, RunStageChanged) == [], "no stage may start"
