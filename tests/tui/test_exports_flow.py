"""Export what is shown: Table I, the design and the tasks as Markdown or CSV (with the run's
metadata), the BOM (asks before replacing a file, carries the metadata), an SVG screenshot;
from a key and from the command palette. A replayed real run (one task, every stage)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from textual.message import Message
from textual.pilot import Pilot
from textual.widgets import Input

from app.commands import action_catalogue
from app.dialogs.confirm_dialog import ConfirmDialog
from app.dialogs.path_dialog import PathDialog
from app.main import CodesignApp
from app.messages import RunFinished
from app.widgets.studies_panel import StudiesPanel
from tests.tui.conftest import of_type, wait_for
from tests.tui.fake_runner import RecordedRun, ReplayRunner


async def _replayed(app: CodesignApp, pilot: Pilot, messages: list[Message]) -> None:
    await pilot.press("f5")
    await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
    await app.workers.wait_for_complete()
    await pilot.pause(0.2)


async def _export(app: CodesignApp, pilot: Pilot, path: Path) -> None:
    await pilot.press("ctrl+e")
    assert isinstance(app.screen, PathDialog)
    app.screen.query_one("#path-input", Input).value = str(path)
    await pilot.press("enter")
    await pilot.pause()


async def test_results_export_as_markdown_and_csv_and_the_bom_asks_before_replacing(
    recorded_run: RecordedRun, tmp_path: Path
) -> None:
    """One replayed run for both exports: the results as Markdown and CSV (a second export to
    the same file asks first), then the BOM from Selection (replacing a file asks first, the
    file carries the run's metadata)."""
    messages: list[Message] = []
    app = CodesignApp(recorded_run.session, runner=ReplayRunner(recorded_run))
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await _replayed(app, pilot, messages)
        outcome = recorded_run.outcome
        design = outcome.codesign.design
        document = tmp_path / "results.md"
        await _export(app, pilot, document)
        text = document.read_text()
        assert "- N_t: 1" in text and "- co-design solver: fatrop" in text
        assert "## Table I: mean per task" in text and "## Design per joint" in text
        assert f"| {design.motor_mass[0]:.6g} |" in text
        await _export(app, pilot, tmp_path / "results.csv")
        tables = {p.name for p in tmp_path.glob("results_*.csv")}
        assert tables == {"results_design.csv", "results_tasks.csv", "results_table1.csv"}
        rows = list(
            csv.DictReader(
                line
                for line in io.StringIO((tmp_path / "results_table1.csv").read_text())
                if not line.startswith("#")
            )
        )
        assert rows[0]["case"] == "Baseline design + trajectory"
        baseline = outcome.comparison.cases[0]
        assert float(rows[0]["mean_energy_J"]) == float(f"{baseline.mean_energy:.6g}")

        # A second export to the same file asks first; "n" keeps the file.
        document.write_text("mine")
        await pilot.press("ctrl+e")
        app.screen.query_one("#path-input", Input).value = str(document)
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmDialog)
        await pilot.press("n")
        assert document.read_text() == "mine"
        await pilot.pause()
        assert not isinstance(app.screen, (ConfirmDialog, PathDialog)), app.screen

        await pilot.press("6")
        bom = tmp_path / "bom.csv"
        bom.write_text("old")
        await pilot.pause()
        await pilot.press("b")
        await pilot.pause()
        assert isinstance(app.screen, PathDialog), (
            app.screen.focused,
            app.screen.query_one("#tabs").active,
            [n.message for n in app.notification_log],
        )
        app.screen.query_one("#path-input", Input).value = str(bom)
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, ConfirmDialog), "replacing a file asks first"
        await pilot.press("y")
        await pilot.pause()
        text = bom.read_text()
        assert text.startswith("# run: ") and "# N_p: 12\n" in text
        winner = recorded_run.outcome.selection.candidates[0]
        assert winner.parts[0].motor.part_number in text
        assert oct(bom.stat().st_mode & 0o777) in {"0o644", "0o664"}


async def test_screenshot_from_a_key_and_exports_in_the_palette(quick_session: Path) -> None:
    ids = {binding.id for _, binding in action_catalogue()}
    assert {"export_results", "screenshot"} <= ids, "both are palette commands"
    app = CodesignApp(quick_session)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f12")
        await pilot.pause()
        shots = list(quick_session.parent.glob("codesign-tui_*.svg"))
        assert len(shots) == 1 and shots[0].read_text().lstrip().startswith("<svg")


async def test_one_point_is_one_point(quick_session: Path) -> None:
    app = CodesignApp(quick_session)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("8")
        panel = app.screen.query_one(StudiesPanel)
        panel.begin(panel.kind, ("a",), 1)
        assert "1 point to go" in str(panel.query_one("#studies-progress").render())
        app.screen.query_one(StudiesPanel).set_running(False)
