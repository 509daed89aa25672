"""Pilot tests of the session side: open, edit tasks and settings, save, errors, keys."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import Input, SelectionList, Static

from app.commands import DesignerCommands, action_catalogue
from app.dialogs.confirm_dialog import ConfirmDialog
from app.dialogs.error_dialog import ErrorDialog
from app.dialogs.path_dialog import PathDialog
from app.dialogs.task_dialog import TaskDialog
from app.main import CodesignApp
from app.screens.help_screen import HelpScreen
from app.screens.main_screen import MainScreen
from sessions import load_session
from sessions.toml_io import DEFAULTS_DIR
from tests.helpers import DATA_DIR
from tests.tui.conftest import wait_for
from tests.tui.fake_runner import FakeRunner


def main_screen(app: CodesignApp) -> MainScreen:
    screen = app.screen_stack[1]
    assert isinstance(screen, MainScreen)
    return screen


async def test_edit_a_task_through_the_dialog(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("2", "e")
        assert isinstance(app.screen, TaskDialog)
        await pilot.press("tab", "tab", "tab", "end", "backspace", "2", "enter")
        await pilot.pause()
        spec = main_screen(app).controller.spec
        assert spec.tasks.generate is None, "editing a generated task lists all of them"
        assert len(spec.tasks.listed) == 2
        assert spec.tasks.listed[0].weight == 2.0
        assert main_screen(app).controller.dirty


async def test_task_dialog_refuses_a_start_outside_the_limits(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("2", "a")
        dialog = app.screen
        assert isinstance(dialog, TaskDialog)
        dialog.query_one("#task-start", Input).value = "9, 0, 0"
        await pilot.press("enter")
        await pilot.pause()
        assert app.screen is dialog, "an invalid task must not close the dialog"
        error = str(dialog.query_one("#task-error", Static).render())
        assert "outside the joint limits" in error
        await pilot.press("escape")
        assert main_screen(app).controller.spec.tasks.count == 2


async def test_duplicate_delete_and_generate_tasks(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("2", "c")
        assert main_screen(app).controller.spec.tasks.count == 3
        await pilot.press("d")
        assert isinstance(app.screen, ConfirmDialog), "a delete asks first"
        await pilot.press("n")
        assert main_screen(app).controller.spec.tasks.count == 3
        await pilot.press("d", "y")
        assert main_screen(app).controller.spec.tasks.count == 2
        await pilot.press("g")
        dialog = app.screen
        dialog.query_one("#generate-count", Input).value = "5"
        dialog.query_one("#generate-seed", Input).value = "11"
        await pilot.press("enter")
        await pilot.pause()
        tasks = main_screen(app).controller.spec.tasks
        assert tasks.generate is not None and (tasks.generate.count, tasks.generate.seed) == (5, 11)


async def test_weight_edits_are_validated(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("3")
        await pilot.click("#setting-w_t")
        await pilot.press("end", "backspace", "n", "a", "n")  # "10" -> "1nan"
        await pilot.pause()
        screen = main_screen(app)
        assert screen.controller.spec.weights.w_t == 10.0, "the form holds a text being typed"
        await pilot.press("home", "delete")  # "nan"
        await pilot.pause()
        assert screen.controller.spec.weights.w_t == 10.0, "NaN must be refused"
        assert "refused" in str(screen.query_one("#settings-error", Static).render())
        await pilot.press("end", "backspace", "backspace", "backspace", "minus", "1")
        await pilot.pause()
        assert screen.controller.spec.weights.w_t == 10.0, "a negative weight must be refused"
        assert "must be > 0" in str(screen.query_one("#settings-error", Static).render())
        await pilot.press("backspace", "backspace", "2", "0", "enter")
        await pilot.pause()
        assert screen.controller.spec.weights.w_t == 20.0
        assert str(screen.query_one("#settings-error", Static).render()) == ""


async def test_task_and_setting_edits_both_stick(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("2", "c")  # three tasks
        await pilot.press("3")
        await pilot.click("#setting-points")
        await pilot.press("end", "backspace", "backspace", "8", "escape")  # left: committed
        await pilot.pause()
        spec = main_screen(app).controller.spec
        assert (spec.tasks.count, spec.transcription.points) == (3, 8)


async def test_path_input_completes_with_tab(tmp_path: Path) -> None:
    (tmp_path / "sessions_here").mkdir()
    app = CodesignApp(runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("ctrl+o")
        field = app.screen.query_one("#path-input", Input)
        field.value = str(tmp_path / "sess")
        await pilot.pause(0.2)
        await pilot.press("tab")
        assert field.value == f"{tmp_path / 'sessions_here'}/"


async def test_default_session_save_asks_for_a_path(tmp_path: Path) -> None:
    app = CodesignApp(runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("ctrl+s")
        assert isinstance(app.screen, PathDialog)
        target = tmp_path / "mine.toml"
        app.screen.query_one("#path-input", Input).value = str(target)
        await pilot.press("enter")
        await pilot.pause()
        assert target.is_file()
        assert load_session(target).name == "arm3-paper"
        assert main_screen(app).controller.path == target
        await pilot.press("ctrl+s")  # now saves in place, no dialog
        assert isinstance(app.screen, MainScreen)


async def test_open_a_session_through_the_dialog(quick_session: Path) -> None:
    app = CodesignApp(runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("ctrl+o")
        app.screen.query_one("#path-input", Input).value = str(quick_session)
        await pilot.press("enter")
        await pilot.pause()
        assert main_screen(app).controller.spec.name == "arm3-quick"
        assert main_screen(app).controller.path == quick_session


async def test_a_broken_urdf_shows_what_to_fix(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        main_screen(app).open_path(DATA_DIR / "urdf" / "mass_negative.urdf")
        await pilot.pause()
        assert isinstance(app.screen, ErrorDialog)
        assert "mass" in app.screen.message
        await pilot.press("enter")
        assert isinstance(app.screen, MainScreen)


async def test_a_missing_session_file_falls_back_with_a_dialog(tmp_path: Path) -> None:
    app = CodesignApp(tmp_path / "nope.toml", runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        assert isinstance(app.screen, ErrorDialog)
        assert "not found" in app.screen.message


async def test_every_action_has_an_id_a_tooltip_and_a_palette_entry() -> None:
    catalogue = list(action_catalogue())
    for _tab, binding in catalogue:
        assert binding.id and binding.tooltip, binding
    app = CodesignApp(runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        provider = DesignerCommands(main_screen(app))
        hits = [hit async for hit in provider.discover()]
        assert len(hits) == len(catalogue)
        await pilot.press("f1")
        assert isinstance(app.screen, HelpScreen)
        await pilot.press("escape")
        await wait_for(pilot, lambda: isinstance(app.screen, MainScreen), what="help closed")


async def test_palette_runs_a_panel_action(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        main_screen(app).run_panel_action("tasks", "duplicate")
        await wait_for(
            pilot, lambda: main_screen(app).controller.spec.tasks.count == 3, what="duplicate"
        )


def _session_with_extra_file(folder: Path, extra: Path) -> Path:
    text = (DEFAULTS_DIR / "quick.toml").read_text(encoding="utf-8")
    path = folder / "extra.toml"
    path.write_text(text.replace("extra_files = []", f'extra_files = ["{extra}"]'), "utf-8")
    return path


async def test_a_bad_catalogue_file_shows_what_to_fix(tmp_path: Path) -> None:
    bad = DATA_DIR / "catalogues" / "motors_negative_mass.csv"
    app = CodesignApp(_session_with_extra_file(tmp_path, bad), runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        await wait_for(pilot, lambda: isinstance(app.screen, ErrorDialog), what="the error")
        assert app.screen.title_text == "The catalogue cannot be loaded"
        assert "motors_negative_mass.csv" in app.screen.message


async def test_the_settings_offer_the_families_of_the_sessions_files(
    quick_session: Path, tmp_path: Path
) -> None:
    extra = _session_with_extra_file(tmp_path, DATA_DIR / "catalogues" / "user_motors.csv")
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(120, 40)) as pilot:
        families = main_screen(app).query_one("#setting-families", SelectionList)
        offered = {families.get_option_at_index(i).value for i in range(families.option_count)}
        assert "Test flat" not in offered
        main_screen(app).open_path(extra)
        await pilot.pause()
        assert isinstance(app.screen, MainScreen), "the user's file is a valid catalogue"
        offered = {families.get_option_at_index(i).value for i in range(families.option_count)}
        assert "Test flat" in offered
