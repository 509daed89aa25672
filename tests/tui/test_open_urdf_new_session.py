"""Opening a URDF from the open dialog (issue 24 item 4) offers a new session for the robot,
written beside it by default (`codesign-tui new`) and opened; an existing file is replaced
only after asking; a floating-base or broken URDF gets a dialog with its one-line reason and
writes nothing. `r` keeps the old way: the robot goes into the current session."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import Input

from app.dialogs.confirm_dialog import ConfirmDialog
from app.dialogs.error_dialog import ErrorDialog
from app.dialogs.path_dialog import PathDialog
from app.dialogs.urdf_choice_dialog import UrdfChoiceDialog
from app.main import CodesignApp
from app.screens.main_screen import MainScreen
from tests.helpers import DATA_DIR, example_robot_data_dir
from tests.tui.conftest import wait_for
from tests.tui.fake_runner import FakeRunner


def _robot(relative: str) -> Path:
    root = example_robot_data_dir()
    assert root is not None, "example-robot-data (a test dependency) is not installed"
    return root / relative


ARM3 = Path(__file__).parents[2] / "codesign" / "model" / "robots" / "arm3.urdf"
SOLO12 = "solo_description/robots/solo12.urdf"


def _main(app: CodesignApp) -> MainScreen:
    screen = app.screen_stack[1]
    assert isinstance(screen, MainScreen)
    return screen


async def _open_urdf(app: CodesignApp, pilot, urdf: Path, key: str) -> None:
    """ctrl+o, type the URDF's path, Enter; answer the URDF question with `key`."""
    await pilot.press("ctrl+o")
    app.screen.query_one("#path-input", Input).value = str(urdf)
    await pilot.press("enter")
    await pilot.pause()
    assert isinstance(app.screen, UrdfChoiceDialog), "a URDF asks what to make of it"
    await pilot.press(key)
    await pilot.pause()


async def _write_as(app: CodesignApp, pilot, target: Path) -> None:
    assert isinstance(app.screen, PathDialog)
    app.screen.query_one("#path-input", Input).value = str(target)
    await pilot.press("enter")
    await pilot.pause()


async def test_a_urdf_opens_as_a_new_session_beside_it(quick_session: Path, tmp_path: Path):
    urdf = tmp_path / "robots" / "arm3.urdf"  # the bundled arm: new_session takes 3 s, UR3 5 s
    urdf.parent.mkdir()
    urdf.write_text(ARM3.read_text())
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await _open_urdf(app, pilot, urdf, "s")
        target = urdf.with_suffix(".toml")
        assert app.screen.query_one("#path-input", Input).value == str(target), "beside it"
        await pilot.press("enter")
        controller = _main(app).controller
        await wait_for(pilot, lambda: controller.path == target, what="the new session opened")
        assert controller.spec.robot.urdf_path == urdf
        assert controller.robot is not None and len(controller.robot.joint_names) == 3
        written = target.read_text()
        assert written.startswith("# codesign-tui session")

        await _open_urdf(app, pilot, urdf, "s")  # again, onto the same file: asks first
        await _write_as(app, pilot, target)
        assert isinstance(app.screen, ConfirmDialog)
        assert "arm3.toml already exists" in app.screen.message
        await pilot.press("n")
        await pilot.pause()
        assert isinstance(app.screen, MainScreen) and target.read_text() == written


async def test_a_floating_base_urdf_says_why_and_writes_nothing(
    quick_session: Path, tmp_path: Path
) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        for urdf, expected in (
            (_robot(SOLO12), "floating-base robot"),
            (DATA_DIR / "urdf" / "not_xml.urdf", "not_xml.urdf"),
        ):
            await _open_urdf(app, pilot, urdf, "s")
            target = tmp_path / f"{urdf.stem}.toml"
            await _write_as(app, pilot, target)
            await wait_for(pilot, lambda: isinstance(app.screen, ErrorDialog), what="the error")
            dialog = app.screen
            assert isinstance(dialog, ErrorDialog)
            assert dialog.title_text == f"No session written for {urdf.name}"
            assert expected in dialog.message and "\n" not in dialog.message, dialog.message
            assert not target.exists()
            await pilot.press("enter")
            await pilot.pause()
        assert _main(app).controller.path == quick_session, "the session stays open"


async def test_r_puts_the_robot_into_this_session(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await _open_urdf(app, pilot, DATA_DIR / "urdf" / "valid_two_joint.urdf", "r")
        controller = _main(app).controller
        await wait_for(pilot, lambda: controller.robot is not None, what="the robot")
        assert controller.path == quick_session and len(controller.robot.joint_names) == 2
