"""CSV rows of a catalogue file, with typed accessors whose errors name file, row and column.

Rows are numbered as a spreadsheet shows them: the header is row 1, the first data row is row 2.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from catalogues.errors import CatalogueError
from catalogues.file_kind import KindDecision

if TYPE_CHECKING:
    from _csv import Reader

MISSING = frozenset({"", "n/a"})
"""Cell texts that mean "not given" (compared after stripping, case-insensitive)."""
TRUE_TEXTS = frozenset({"yes", "true", "1"})
FALSE_TEXTS = frozenset({"no", "false", "0"})

FORMAT_HINT = "see catalogues/FORMAT.md for the expected columns and units"


@dataclass(frozen=True, slots=True)
class CsvRow:
    """One data row of a CSV file, with typed accessors that raise `CatalogueError`."""

    path: Path
    line: int
    """Row number as a spreadsheet shows it (header = 1)."""
    cells: dict[str, str]

    def error(self, column: str, problem: str, hint: str = FORMAT_HINT) -> CatalogueError:
        """A `CatalogueError` naming this file, row and `column`."""
        where = f"{self.path}: row {self.line}, column '{column}'"
        return CatalogueError(f"{where}: {problem}", hint=hint)

    def raw(self, column: str) -> str:
        """The stripped cell text ("" when the file has no such column)."""
        return self.cells.get(column, "").strip()

    def text(self, column: str, *, required: bool = False) -> str:
        """The cell text; raises when `required` and the cell is missing."""
        value = self.raw(column)
        if required and value.casefold() in MISSING:
            raise self.error(column, "a value is required but the cell is empty")
        return value

    def number(self, column: str, per_si: float = 1.0, *, required: bool = False) -> float:
        """The cell as a finite, non-negative float divided by `per_si`; NaN when missing."""
        value = self.text(column, required=required)
        if value.casefold() in MISSING:
            return math.nan
        try:
            parsed = float(value)
        except ValueError:
            raise self.error(column, f"'{value}' is not a number") from None
        if not math.isfinite(parsed):
            raise self.error(column, f"'{value}' is not a finite number")
        if parsed < 0.0:
            raise self.error(column, f"negative value {value}", "physical magnitudes are >= 0")
        return parsed / per_si

    def flag(self, column: str) -> bool:
        """A required yes/no cell (also true/false, 1/0)."""
        value = self.text(column, required=True).casefold()
        if value in TRUE_TEXTS:
            return True
        if value in FALSE_TEXTS:
            return False
        raise self.error(column, f"'{value}' is not yes/no")

    def source(self) -> str:
        """The ``source`` cell, or the file name and row when the file gives none."""
        return self.text("source") or f"{self.path.name}, row {self.line}"


def read_rows(
    path: Path, required: Sequence[str], *, kind: KindDecision | None = None
) -> list[CsvRow]:
    """Read a CSV file into rows, checking the header and the field count of every row.

    Args:
        path: The CSV file.
        required: Columns the header must have.
        kind: What the file was taken for, named in a header error.
    """
    with _reading(path), path.open(newline="", encoding="utf-8-sig") as handle:
        reader = csv.reader(handle, strict=True)
        header = [name.strip() for name in next(reader, [])]
        _check_header(path, header, required, kind)
        return _collect_rows(path, reader, header)


def read_header(path: Path) -> list[str]:
    """The column names of a CSV file's first row (errors as for `read_rows`)."""
    with _reading(path), path.open(newline="", encoding="utf-8-sig") as handle:
        return [name.strip() for name in next(csv.reader(handle, strict=True), [])]


@contextmanager
def _reading(path: Path) -> Iterator[None]:
    """Turn the errors of reading `path` as CSV into one-line `CatalogueError`s."""
    try:
        yield
    except FileNotFoundError:
        raise CatalogueError(
            f"{path}: catalogue file not found", hint="check the path in the session or CLI"
        ) from None
    except IsADirectoryError:
        raise CatalogueError(f"{path}: is a folder, not a CSV file", hint=FORMAT_HINT) from None
    except UnicodeDecodeError:
        raise CatalogueError(f"{path}: not a UTF-8 text CSV file", hint=FORMAT_HINT) from None
    except csv.Error as error:
        raise CatalogueError(f"{path}: malformed CSV ({error})", hint=FORMAT_HINT) from None
    except OSError as error:
        message = f"{path}: cannot read ({error.strerror})"
        raise CatalogueError(message, hint="check the path and its permissions") from None


def _check_header(
    path: Path, header: list[str], required: Sequence[str], kind: KindDecision | None
) -> None:
    if not any(header):
        raise CatalogueError(f"{path}: row 1: empty file or empty header", hint=FORMAT_HINT)
    duplicated = sorted({name for name in header if header.count(name) > 1})
    if duplicated:
        raise CatalogueError(
            f"{path}: row 1 (header): duplicated column(s) {', '.join(duplicated)}",
            hint="each column may appear once",
        )
    missing = [column for column in required if column not in header]
    if missing:
        taken_as = f"{kind.description}; " if kind is not None else ""
        raise CatalogueError(
            f"{path}: {taken_as}row 1 (header) lacks required column(s) {', '.join(missing)}",
            hint=FORMAT_HINT,
        )


def _collect_rows(path: Path, reader: Reader, header: list[str]) -> list[CsvRow]:
    rows: list[CsvRow] = []
    for fields in reader:
        number = reader.line_num
        if not any(field.strip() for field in fields):
            continue
        if len(fields) != len(header):
            raise CatalogueError(
                f"{path}: row {number}: {len(fields)} fields where the header has {len(header)}",
                hint="quote cells that contain commas; every row needs one cell per column",
            )
        rows.append(CsvRow(path, number, dict(zip(header, fields, strict=True))))
    return rows
