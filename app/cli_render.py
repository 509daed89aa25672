"""How the CLI prints: result tables on stdout (table, CSV or JSON), progress and errors on stderr.

Results are rendered from the run's `summary.json` document (`sessions.runs.batch_outputs`), so the
terminal table, `--format csv`, `--format json` and the file in `--out` always agree.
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
from rich.measure import Measurement
from rich.table import Table
from rich.text import Text

from app.cli_rated import (
    RATED_HEADER,
    RATED_MARK,
    RATED_TITLE,
    REOPTIMISED_HEADER,
    marker,
    rated_rows,
    recorded,
    reoptimised_joints,
)
from app.column_format import format_columns
from codesign.numbers import fixed, signed_percent
from codesign.studies.compare import CASE_TITLES, Case
from codesign.studies.validation import VALIDATION_TITLES
from sessions.runs.batch_outputs import json_ready, summary_text


class OutputFormat(StrEnum):
    """How results are printed on stdout."""

    TABLE = "table"
    CSV = "csv"
    JSON = "json"


SELECTION_ROWS_SHOWN = 10
"""Ranked combinations shown in the terminal table (all of them go to ranking.csv)."""
SELECTION_TITLE = "Selection: ranked catalogue combinations"

UNBOUNDED_WIDTH = 100_000
"""Width offered when measuring a table's natural width."""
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


def text_table(header: Sequence[str], rows: Iterable[Sequence[str]], *, title: str = "") -> Table:
    """A rich table of text cells; columns of numbers are right-aligned."""
    table = Table(title=title or None, title_justify="left", show_edge=False, pad_edge=False)
    cells = [list(row) for row in rows]
    for index, name in enumerate(header):
        numeric = bool(cells) and all(_is_number(row[index]) for row in cells)
        table.add_column(Text(name), justify="right" if numeric else "left")
    for row in cells:
        table.add_row(*(Text(cell) for cell in row))
    return table


def print_table(
    console: Console, header: Sequence[str], rows: Iterable[Sequence[str]], *, title: str = ""
) -> None:
    """Print `text_table` of the cells."""
    console.print(text_table(header, rows, title=title))


def _fits(console: Console, table: Table) -> bool:
    """Whether the table's natural width fits the console (else rich squeezes and wraps it)."""
    unbounded = console.options.update(max_width=UNBOUNDED_WIDTH)
    return Measurement.get(console, unbounded, table).maximum <= console.width


def print_selection(console: Console, selection: Sequence[Mapping[str, Any]]) -> None:
    """The ranked combinations, in the widest layout that fits the console: one row per rank
    with every joint's parts; else the metrics, then the parts per rank with a column per
    joint; else the parts one row per rank and joint (ranking.csv always has everything)."""
    shown = selection[:SELECTION_ROWS_SHOWN]
    _, header, rows = _selection_block(selection)
    wide = text_table(header, format_columns(rows), title=SELECTION_TITLE)
    if _fits(console, wide):
        console.print(wide)
        return
    metrics = _metrics_table(console, header, rows)
    console.print(metrics)
    joints = [part["joint"] for part in shown[0]["parts"]] if shown else []
    marked = any(entry.get("reoptimised_under_ratings") for entry in shown)
    note = f"; {RATED_MARK} re-optimised under its ratings" if marked else ""
    by_joint = text_table(
        ["rank", *joints],
        [
            [str(entry["rank"]), *(_parts(part) + marker(entry, part) for part in entry["parts"])]
            for entry in shown
        ],
        title=f"Parts per joint (motor/gearhead part numbers{note})",
    )
    console.print()
    if _fits(console, by_joint):
        console.print(by_joint)
        return
    long_rows = [  # the rank on its first joint's row only, so the ranks stand out
        [
            str(entry["rank"]) if index == 0 else "",
            part["joint"],
            part["motor"],
            part["gearhead"] + marker(entry, part),
        ]
        for entry in shown
        for index, part in enumerate(entry["parts"])
    ]
    console.print(
        text_table(
            ["rank", "joint", "motor", "gearhead"], long_rows, title=f"Parts (part numbers{note})"
        )
    )


def _metrics_table(console: Console, header: list[str], rows: list[list[Any]]) -> Table:
    """The ranking without the parts: with the re-optimised joints when they fit (else the
    table of re-optimised designs below names them)."""
    count = 7 if REOPTIMISED_HEADER in header else 6
    table = text_table(
        header[:count], format_columns([r[:count] for r in rows]), title=SELECTION_TITLE
    )
    if count == 6 or _fits(console, table):
        return table
    return text_table(header[:6], format_columns([r[:6] for r in rows]), title=SELECTION_TITLE)


def _parts(part: Mapping[str, Any]) -> str:
    return f"{part['motor']}/{part['gearhead']}"


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return text == "-"
    return True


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


_Block = tuple[str, list[str], list[list[Any]]]


def _summary_blocks(summary: Mapping[str, Any]) -> list[_Block]:
    """(title, header, rows) of every part of the summary that is present."""
    blocks: list[_Block] = []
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
        blocks.append(_selection_block(summary["selection"]))
        rated = rated_rows(summary["selection"][:SELECTION_ROWS_SHOWN], formatted=False)
        if rated:
            blocks.append((RATED_TITLE, RATED_HEADER, rated))
        blocks += _winner_margin_blocks(summary)
    return blocks


def _temperature_cells(row: Mapping[str, Any] | None) -> list[Any]:
    """peak, steady, max (degC) and margin (%) of a winding temperature row."""
    row = row or {}
    return [row.get("peak_C"), row.get("steady_C"), row.get("max_C"), row.get("margin_pct")]


TEMPERATURE_HEADER = ["peak [°C]", "steady [°C]", "max [°C]", "margin [%]"]


def _fitted_thermal_blocks(design: Sequence[Mapping[str, Any]]) -> list[_Block]:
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


def _margin_rows(winner: Mapping[str, Any]) -> list[list[Any]]:
    """One row per joint and check (a long table that fits 80 columns): the winding
    temperature, then each margin as text in fixed notation, the tightest marked."""
    rows: list[list[Any]] = []
    for part in winner["parts"]:
        joint, motor = part["joint"], part["motor"]
        heat = part.get("winding_temperature") or {}
        if heat:
            figures = [heat.get("steady_C"), heat.get("peak_C"), heat.get("max_C")]
            text = " / ".join("-" if v is None else fixed(float(v)) for v in figures)
            rows.append([joint, motor, "winding steady / peak / max", f"{text} °C"])
            joint = motor = ""
        margins = {k: v for k, v in part.get("margins_pct", {}).items() if v is not None}
        tightest = min(margins, key=lambda k: margins[k]) if margins else None
        for name, pct in margins.items():
            mark = "  <- tightest" if name == tightest else ""
            rows.append([joint, motor, name, signed_percent(float(pct) / 100.0, 1) + mark])
            joint = motor = ""
    return rows


def _winner_margin_blocks(summary: Mapping[str, Any]) -> list[_Block]:
    """The winner's thermal figures and margins per joint, and what to relax without one."""
    blocks: list[_Block] = []
    checks = summary.get("selection_checks", {})
    ambient = checks.get("ambient_temperature_C")
    selection = summary["selection"]
    if selection:
        at = f" at {ambient:g} °C ambient" if ambient is not None else ""
        header = ["joint", "motor", "check", "margin"]
        blocks.append(
            (f"Winner: winding temperature{at} and margins", header, _margin_rows(selection[0]))
        )
    relax = checks.get("relax", [])
    if relax:
        blocks.append(("Selection: what to relax", ["joint with no catalogue pair left"], [
            [line] for line in relax
        ]))  # fmt: skip
    return blocks


def _multistart_block(multistart: Mapping[str, Any]) -> _Block:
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


def _energy_split_block(cases: Mapping[str, Any]) -> _Block | None:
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


def _selection_block(selection: Sequence[Mapping[str, Any]]) -> _Block:
    """The ranked catalogue combinations (the first `SELECTION_ROWS_SHOWN`)."""
    joints = [part["joint"] for part in selection[0]["parts"]] if selection else []
    header = ["rank", "total cost", "Δ rank 1", "energy [J]", "duration [s]", "mass [kg]"]
    rated = recorded(selection)
    header += [REOPTIMISED_HEADER] if rated else []
    header += [f"{joint} motor/gearhead" for joint in joints]
    best = selection[0]["cost"] if selection else math.nan
    rows = [
        [
            entry["rank"],
            entry["cost"],
            entry["cost"] - best,
            entry["energy_J"],
            entry["duration_s"],
            entry["actuator_mass_kg"],
            *([reoptimised_joints(entry)] if rated else []),
            *(_parts(part) for part in entry["parts"]),
        ]
        for entry in selection[:SELECTION_ROWS_SHOWN]
    ]
    return (SELECTION_TITLE, header, rows)


def _csv_cell(value: Any) -> Any:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, tuple | list):
        return " ".join(str(item) for item in value)
    return value
