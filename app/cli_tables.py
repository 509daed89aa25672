"""Rich tables of text cells for the CLI: their layout (numbers right-aligned) and whether a
table fits the console at its natural width."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from rich.console import Console
from rich.measure import Measurement
from rich.table import Table
from rich.text import Text

Block = tuple[str, list[str], list[list[Any]]]
"""(title, header, rows) of one table of a printed result, before its cells are formatted."""

UNBOUNDED_WIDTH = 100_000
"""Width offered when measuring a table's natural width."""


def text_table(header: Sequence[str], rows: Iterable[Sequence[str]], *, title: str = "") -> Table:
    """A rich table of text cells; columns of numbers are right-aligned."""
    table = Table(title=title or None, title_justify="left", show_edge=False, pad_edge=False)
    cells = [list(row) for row in rows]
    for index, name in enumerate(header):
        numeric = bool(cells) and all(is_number(row[index]) for row in cells)
        table.add_column(Text(name), justify="right" if numeric else "left")
    for row in cells:
        table.add_row(*(Text(cell) for cell in row))
    return table


def print_table(
    console: Console, header: Sequence[str], rows: Iterable[Sequence[str]], *, title: str = ""
) -> None:
    """Print `text_table` of the cells."""
    console.print(text_table(header, rows, title=title))


def fits(console: Console, table: Table) -> bool:
    """Whether the table's natural width fits the console (else rich squeezes and wraps it)."""
    unbounded = console.options.update(max_width=UNBOUNDED_WIDTH)
    return Measurement.get(console, unbounded, table).maximum <= console.width


def is_number(text: str) -> bool:
    """Whether a cell reads as a number (`-` marks a missing one)."""
    try:
        float(text)
    except ValueError:
        return text == "-"
    return True
