"""Pilot test of the Robot tab's payload-frame picker."""

from __future__ import annotations

from pathlib import Path

from app.dialogs.error_dialog import ErrorDialog
from app.dialogs.frame_dialog import FrameDialog
from app.main import CodesignApp
from app.screens.main_screen import MainScreen
from sessions.toml_io import DEFAULTS_DIR
from tests.helpers import DATA_DIR
from tests.tui.conftest import wait_for
from tests.tui.fake_runner import FakeRunner

TWO_JOINT_URDF = DATA_DIR / "urdf" / "valid_two_joint.urdf"


def _session_without_payload_frame(folder: Path) -> Path:
    """The quick session on a URDF that has no link called "tool"."""
    text = (DEFAULTS_DIR / "quick.toml").read_text(encoding="utf-8")
    text = text.replace('urdf = "arm3"', f'urdf = "{TWO_JOINT_URDF}"')
    text = text.replace('payload_frame = "payload"', 'payload_frame = "tool"')
    path = folder / "two_joint.toml"
    path.write_text(text, encoding="utf-8")
    return path


async def test_pick_a_payload_frame_after_the_missing_frame_error(tmp_path: Path) -> None:
    """After the error, Escape in the frame dialog keeps the frame (nothing changes); picking
    one then loads the robot. (One app for both: an app start each before.)"""
    app = CodesignApp(_session_without_payload_frame(tmp_path), runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, ErrorDialog), what="the error")
        error = app.screen
        assert isinstance(error, ErrorDialog)
        assert "no frame named 'tool'" in error.message
        assert "leaf links first: fore, base, upper" in error.message
        await pilot.press("escape")
        screen = app.screen
        assert isinstance(screen, MainScreen) and screen.controller.robot is None
        await pilot.click("#robot-payload-frame")
        assert isinstance(app.screen, FrameDialog)
        await pilot.press("escape")
        await pilot.pause()
        assert app.screen is screen and screen.controller.spec.robot.payload_frame == "tool"
        assert not screen.controller.dirty
        await pilot.press("1", "p")
        dialog = app.screen
        assert isinstance(dialog, FrameDialog)
        assert dialog.frames == ("fore", "base", "upper")
        await pilot.press("down", "down", "enter")
        await pilot.pause()
        assert app.screen is screen
        assert screen.controller.spec.robot.payload_frame == "upper"
        assert (
            screen.controller.robot is not None
            and screen.controller.robot.payload_anchor.name == "upper"
        )
        assert screen.controller.dirty
