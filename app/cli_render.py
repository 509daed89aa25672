"""How the CLI prints: result tables on stdout (table, CSV or JSON), progress and errors on stderr.

Results are rendered from the run's `summary.json` document (`sessions.runs.batch_outputs`), so the
terminal table, `--format csv`, `--format json` and the file in `--out` always agree. The
ranking's tables are laid out by `app.cli_selection`, every table by `app.cli_tables`.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys
from collections.abc import Iterable, Mapping, Sequence
from enum import StrEnum
from typing import Any

from rich.console import Console

from app.cli_rated import RATED_HEADER, RATED_TITLE, rated_rows
from app.cli_selection import (
    SELECTION_ROWS_SHOWN,
    SELECTION_TITLE,
    print_selection,
    selection_block,
    winner_margin_blocks,
)
from app.cli_tables import Block, print_table
from app.column_format import format_columns
from codesign.studies.compare import CASE_TITLES, Case
from codesign.studies.validation import VALIDATION_TITLES
from sessions.runs.batch_outputs import json_ready, summary_text


class OutputFormat(StrEnum):
    """How results are printed on stdout."""

    TABLE = "table"
    CSV = "csv"
    JSON = "json"


PIPE_WIDTH = 200
"""Width tables are laid out for when stdout is not a terminal (a file or a pipe)."""


def stdout_console() -> Console:
    """The console for results: terminal width, or into a file or pipe `$COLUMNS` when set,
    else `PIPE_WIDTH`."""
    columns = os.environ.get("COLUMNS", "")
    width = None if sys.stdout.isatty() else int(columns) if columns.isdigit() else PIPE_WIDTH
    return Console(highlight=False, soft_wrap=True, width=width)


def stderr_console() -> Console:
    """The console for progress and diagnostics."""
    return Console(stderr=True, highlight=False, soft_wrap=True)


def report_error(message: str) -> None:
    """Print one `error: ...` line on stderr (plain text: no wrapping, no markup)."""
    print(f"error: {' '.join(message.split())}", file=sys.stderr, flush=True)


def report_line(prefix: str, message: str) -> None:
    """Print one `<prefix>: ...` diagnostic line on stderr."""
    print(f"{prefix}: {' '.join(message.split())}", file=sys.stderr, flush=True)


def number(value: Any, digits: int = 4) -> str:
    """A number in running text (`-` for missing or non-finite); table columns use
    `format_columns`, which gives a column one precision."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if isinstance(value, int):
        return str(value)
    return f"{value:.{digits}g}"


def csv_text(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """CSV with full-precision numbers (`repr` of floats) and empty cells for missing values."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([_csv_cell(value) for value in row])
    return buffer.getvalue()


def json_text(value: Any) -> str:
    """Strict JSON (non-finite numbers as null), indented, newline-terminated."""
    return json.dumps(json_ready(value), indent=2, allow_nan=False) + "\n"


def print_records(
    console: Console,
    records: Sequence[Mapping[str, Any]],
    columns: Sequence[tuple[str, str]],
    output: OutputFormat,
    *,
    title: str = "",
) -> None:
    """Print records as a table (`columns` = (key, label)), as CSV or as JSON (every key)."""
    if output is OutputFormat.JSON:
        console.out(json_text(list(records)), end="")
    elif output is OutputFormat.CSV:
        keys = [key for key, _ in columns]
        console.out(csv_text(keys, ([r[k] for k in keys] for r in records)), end="")
    else:
        rows = format_columns([[record[key] for key, _ in columns] for record in records])
        print_table(console, [label for _, label in columns], rows, title=title)


def print_summary(console: Console, summary: Mapping[str, Any], output: OutputFormat) -> None:
    """Print a run's results: Table I, Table II, checks, simulation and the ranked selection."""
    if output is OutputFormat.JSON:
        console.out(summary_text(summary), end="")
        return
    blocks = _summary_blocks(summary)
    if output is OutputFormat.CSV:
        console.out("\n".join(csv_text(header, rows) for _, header, rows in blocks), end="")
        return
    for index, (title, header, rows) in enumerate(blocks):
        if index:
            console.print()
        if title == SELECTION_TITLE:
            print_selection(console, summary["selection"])
        elif title == RATED_TITLE:  # signed, fixed decimals (a column spec could go 1e-04)
            shown = summary["selection"][:SELECTION_ROWS_SHOWN]
            print_table(console, header, rated_rows(shown, formatted=True), title=title)
        else:
            print_table(console, header, format_columns(rows), title=title)
    hidden = len(summary.get("selection", ())) - SELECTION_ROWS_SHOWN
    if hidden > 0:
        console.print(f"... and {hidden} more combinations (see ranking.csv with --out)")


def _summary_blocks(summary: Mapping[str, Any]) -> list[Block]:
    """(title, header, rows) of every part of the summary that is present."""
    blocks: list[Block] = []
    count = f"{summary['tasks']} tasks, {summary['points']} points"
    if "cases" in summary:
        rows = [
            [
                CASE_TITLES[Case(name)],
                row["energy_J"],
                row["duration_s"],
                row["cost"],
                row.get("missed", 0),
                row.get("cost_on_target"),
            ]
            for name, row in summary["cases"].items()
        ]
        validation = summary.get("validation")
        if validation is not None:
            count += f"; held-out: {validation['tasks']} tasks, seed {validation['seed']}"
            for label, row in validation["designs"].items():
                cells = [row["energy_J"], row["duration_s"], row["cost"], row["missed"], None]
                rows.append([VALIDATION_TITLES[label], *cells])
        header = ["case", "energy [J]", "duration [s]", "cost", "missed (>1 mm)", "cost on target"]
        blocks.append((f"Table I: means over tasks ({count})", header, rows))
        split_block = _energy_split_block(summary["cases"])
        if split_block is not None:
            blocks.append(split_block)
    if "design" in summary:
        rows = [[r["joint"], r["motor_mass_kg"], r["gear_ratio"]] for r in summary["design"]]
        blocks.append(("Table II: multi-task design", ["joint", "motor mass [kg]", "ratio"], rows))
    if "multistart" in summary:
        blocks.append(_multistart_block(summary["multistart"]))
    checks = summary.get("checks", {})
    simulation = summary.get("simulation", {})
    if checks or simulation:
        scalars = {k: v for k, v in {**checks, **simulation}.items() if not isinstance(v, list)}
        rows = [[name, value] for name, value in scalars.items()]
        blocks.append(("Checks", ["check", "value"], rows))
    blocks += _fitted_thermal_blocks(summary.get("design", ()))
    if summary.get("warnings"):
        rows = [[index + 1, line] for index, line in enumerate(summary["warnings"])]
        blocks.append(("Warnings", ["#", "warning"], rows))
    if "selection" in summary:
        blocks.append(selection_block(summary["selection"]))
        rated = rated_rows(summary["selection"][:SELECTION_ROWS_SHOWN], formatted=False)
        if rated:
            blocks.append((RATED_TITLE, RATED_HEADER, rated))
        blocks += winner_margin_blocks(summary)
    return blocks


def _temperature_cells(row: Mapping[str, Any] | None) -> list[Any]:
    """peak, steady, max (degC) and margin (%) of a winding temperature row."""
    row = row or {}
    return [row.get("peak_C"), row.get("steady_C"), row.get("max_C"), row.get("margin_pct")]


TEMPERATURE_HEADER = ["peak [°C]", "steady [°C]", "max [°C]", "margin [%]"]


def _fitted_thermal_blocks(design: Sequence[Mapping[str, Any]]) -> list[Block]:
    """The co-design's predicted winding temperature per joint, when it was computed."""
    rows = [
        [row["joint"], *_temperature_cells(row["winding_temperature"]),
         row["winding_temperature"]["reference_motor"],
         "OVER MAX" if _too_hot(row["winding_temperature"]) else "ok"]
        for row in design
        if row.get("winding_temperature")
    ]  # fmt: skip
    if not rows:
        return []
    title = "Co-design winding temperature (fitted motors; thermal figures of the nearest motor)"
    return [(title, ["joint", *TEMPERATURE_HEADER, "figures of", "thermal"], rows)]


def _too_hot(row: Mapping[str, Any]) -> bool:
    """Whether a temperature row is over its maximum (or runs away)."""
    margin = row.get("margin_pct")
    return bool(row.get("runaway")) or (margin is not None and margin < 0.0)


def _multistart_block(multistart: Mapping[str, Any]) -> Block:
    """Every co-design start: its cost and the design it ended at, and the spread."""
    grid = multistart["screen_points"]
    where = f"screened at N_p = {grid}, best refined" if grid else "each solved in full"
    title = (
        f"Multistart: {multistart['starts']} starts ({where}); worst/best "
        f"{number(multistart['worst_over_best'], 5)}"
    )
    if multistart.get("refined_cost") is not None:
        title += f"; refined cost {number(multistart['refined_cost'])}"
    rows = []
    for entry in multistart["designs"]:
        mark = " *" if entry["start"] == multistart["best_start"] else ""
        final = ", ".join(
            f"{r['motor_mass_kg']:.2f} kg/{r['gear_ratio']:.3g}" for r in entry["final"]
        )
        rows.append([f"{entry['start']}{mark}", entry["cost"] if entry["usable"] else None, final])
    return (title, ["start", "cost", "design (mass/ratio per joint)"], rows)


ENERGY_SPLIT_COLUMNS = (
    ("copper", "copper"),
    ("gear_coulomb", "gear + Coulomb"),
    ("viscous", "viscous"),
    ("mechanical", "mechanical"),
    ("negative_discarded", "braking lost"),
    ("total", "total"),
)
"""(summary key, column title) of the energy split table."""


def _energy_split_block(cases: Mapping[str, Any]) -> Block | None:
    """Where each case's energy goes, J, means over tasks (None when no case has a split)."""
    rows = [
        [CASE_TITLES[Case(name)], *(row["energy_split_J"][key] for key, _ in ENERGY_SPLIT_COLUMNS)]
        for name, row in cases.items()
        if "energy_split_J" in row
    ]
    if not rows:
        return None
    header = ["case", *(f"{title} [J]" for _, title in ENERGY_SPLIT_COLUMNS)]
    return ("Energy split: means over tasks (sums to Table I's energy)", header, rows)


def _csv_cell(value: Any) -> Any:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, tuple | list):
        return " ".join(str(item) for item in value)
    return value
