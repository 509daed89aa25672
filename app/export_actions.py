"""Exports from the app: a file written only after asking when it would replace one, the run's
tables (CSV or Markdown, `sessions.runs.exports`) and an SVG screenshot of the screen."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from datetime import datetime
from pathlib import Path

from textual.app import App
from textual.screen import Screen

from app.dialogs.confirm_dialog import ConfirmDialog
from app.dialogs.error_dialog import ErrorDialog
from app.dialogs.path_dialog import PathDialog
from codesign.files import write_text_atomically
from sessions.runs.exports import result_tables, run_metadata, table_csv, tables_markdown
from sessions.runs.pipeline import PipelineOutcome


def write_files(
    screen: Screen[object], files: Sequence[tuple[Path, str]], what: str, then: Callable[[], None]
) -> None:
    """Write `files` ((path, text) pairs) atomically, asking first when any would replace an
    existing file; `then` runs after they were written."""

    def write(go: bool = True) -> None:
        if not go:
            screen.notify(f"{what}: nothing written")
            return
        try:
            for path, text in files:
                write_text_atomically(path, text)
        except OSError as error:
            screen.app.push_screen(ErrorDialog.from_error(f"{what} failed", error))
            return
        then()

    existing = [path for path, _ in files if path.exists()]
    if not existing:
        write()
        return
    names = ", ".join(path.name for path in existing)
    question = ConfirmDialog(
        "Replace existing files?",
        f"{names} already exist{'s' if len(existing) == 1 else ''} in {existing[0].parent}.",
        "Replace",
    )
    screen.app.push_screen(question, write)


def result_files(outcome: PipelineOutcome, path: Path) -> list[tuple[Path, str]]:
    """The files an export to `path` writes: one Markdown document (.md), or one CSV per table
    named `<stem>_<table>.csv` (.csv)."""
    tables, metadata = result_tables(outcome), run_metadata(outcome)
    if path.suffix == ".md":
        return [(path, tables_markdown(tables, metadata))]
    return [
        (path.with_name(f"{path.stem}_{table.name}.csv"), table_csv(table, metadata))
        for table in tables
    ]


def export_results(screen: Screen[object], outcome: PipelineOutcome | None, folder: Path) -> None:
    """Ask where, then write the run's design, tasks and Table I."""
    if outcome is None or not result_tables(outcome):
        screen.notify("No results to export yet: run the session (F5)", severity="warning")
        return
    run = outcome.run_id if outcome.run_id is not None else "unsaved"
    start = folder / f"results_run{run}.md"

    def chosen(path: Path | None) -> None:
        if path is None:
            return
        files = result_files(outcome, path.expanduser().absolute())
        names = ", ".join(str(file) for file, _ in files)
        write_files(screen, files, "Results export", lambda: screen.notify(f"Wrote {names}"))

    dialog = PathDialog(
        "Export results (.md: one document; .csv: one file per table)",
        (".md", ".csv"),
        start,
        must_exist=False,
    )
    screen.app.push_screen(dialog, chosen)


def save_screenshot(app: App[object], folder: Path) -> Path | None:
    """The screen as it is now, as SVG in `folder` (named by the time); None when it failed."""
    name = f"codesign-tui_{datetime.now().strftime('%Y%m%d_%H%M%S')}.svg"
    try:
        saved = app.save_screenshot(name, str(folder))
    except OSError as error:
        app.push_screen(ErrorDialog.from_error("Screenshot failed", error))
        return None
    app.notify(f"Screenshot saved: {saved}")
    return Path(saved)
