"""Load and validate the motor and gearhead catalogue CSV files.

The bundled files live in ``catalogues/data`` (provenance in ``data/SOURCES.md``); a user may add
files in the same format (``catalogues/FORMAT.md``). Every problem with a file raises
`CatalogueError` naming the file, the row (the line number a spreadsheet shows: the header is
row 1, the first data row is row 2) and the column.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING

from catalogues.records import Catalogue, GearheadRecord, MotorRecord
from codesign.errors import CatalogueError

if TYPE_CHECKING:
    from _csv import Reader

DATA_DIR = Path(__file__).resolve().parent / "data"
BUNDLED_MOTORS = DATA_DIR / "maxon_ec_flat_motors.csv"
BUNDLED_GEARHEADS = DATA_DIR / "maxon_gp_gearheads.csv"

RPM = 60.0 / (2.0 * math.pi)
"""rpm per rad/s."""
MISSING = frozenset({"", "n/a"})
"""Cell texts that mean "not given" (compared after stripping, case-insensitive)."""
WITHHELD = "n/a"
"""A derived value the source deliberately withholds (e.g. from inconsistent inputs)."""

MOTOR_NUMBERS: dict[str, tuple[str, float]] = {
    "voltage": ("nominal_voltage_V", 1.0),
    "mass": ("mass_g", 1e3),
    "rotor_inertia": ("rotor_inertia_gcm2", 1e7),
    "torque_constant": ("torque_constant_mNm_per_A", 1e3),
    "terminal_resistance": ("terminal_resistance_ohm", 1.0),
    "nominal_torque": ("nominal_torque_mNm", 1e3),
    "stall_torque": ("stall_torque_mNm", 1e3),
    "nominal_power": ("assigned_power_rating_W", 1.0),
    "no_load_current": ("no_load_current_mA", 1e3),
    "no_load_speed": ("no_load_speed_rpm", RPM),
}
"""Motor record field -> (CSV column, catalogue units per SI unit); all are required columns."""
MOTOR_REQUIRED = (
    "part_number",
    "family",
    "integrated_electronics",
    *(column for column, _ in MOTOR_NUMBERS.values()),
)
MOTOR_CONSTANT_COLUMN = "motor_constant_mNm_per_sqrtW_derived"
MOTOR_CONSTANT_TOLERANCE = 0.01
"""Allowed relative gap between a given motor constant and K_t / sqrt(R)."""

GEARHEAD_NUMBERS: dict[str, tuple[str, float]] = {
    "mass": ("mass_g", 1e3),
    "inertia": ("inertia_gcm2", 1e7),
    "continuous_torque": ("max_continuous_torque_Nm", 1.0),
    "intermittent_torque": ("max_intermittent_torque_Nm", 1.0),
    "max_input_speed_continuous": ("max_continuous_input_speed_rpm", RPM),
}
"""Gearhead field -> (CSV column, catalogue units per SI unit); all are required columns."""
GEARHEAD_REQUIRED = (
    "part_number",
    "family",
    "ratio_absolute",
    "stages",
    "max_efficiency_pct",
    *(column for column, _ in GEARHEAD_NUMBERS.values()),
)
RATIO_TOLERANCE = 1e-4
"""Allowed relative gap between ``ratio_absolute`` and ``ratio_absolute_fraction``."""
COMPATIBILITY_COLUMN = "compatible_ec_flat_motors_in_source"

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


def read_rows(path: Path, required: Sequence[str]) -> list[CsvRow]:
    """Read a CSV file into rows, checking the header and the field count of every row."""
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            reader = csv.reader(handle, strict=True)
            header = [name.strip() for name in next(reader, [])]
            _check_header(path, header, required)
            rows = _collect_rows(path, reader, header)
    except FileNotFoundError:
        raise CatalogueError(
            f"{path}: catalogue file not found", hint="check the path in the session or CLI"
        ) from None
    except UnicodeDecodeError:
        raise CatalogueError(f"{path}: not a UTF-8 text CSV file", hint=FORMAT_HINT) from None
    except csv.Error as error:
        raise CatalogueError(f"{path}: malformed CSV ({error})", hint=FORMAT_HINT) from None
    except OSError as error:
        message = f"{path}: cannot read ({error.strerror})"
        raise CatalogueError(message, hint="check the path and its permissions") from None
    return rows


def _check_header(path: Path, header: list[str], required: Sequence[str]) -> None:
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
        raise CatalogueError(
            f"{path}: row 1 (header) lacks required column(s) {', '.join(missing)}",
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


def _motor_constant(row: CsvRow, torque_constant: float, resistance: float) -> float:
    """K_m = K_t / sqrt(R), cross-checked against the file's derived column when it has one.

    The column's value is used only when K_t or R is missing; ``n/a`` there means the source
    withholds K_m (its K_t is suspect), which gives NaN.
    """
    computed = torque_constant / math.sqrt(resistance) if resistance > 0.0 else math.nan
    if row.raw(MOTOR_CONSTANT_COLUMN).casefold() == WITHHELD:
        return math.nan
    given = row.number(MOTOR_CONSTANT_COLUMN, 1e3)
    if math.isnan(computed):
        return given
    if abs(given - computed) > MOTOR_CONSTANT_TOLERANCE * computed:
        raise row.error(
            MOTOR_CONSTANT_COLUMN,
            f"{given * 1e3:g} mNm/sqrt(W) disagrees with K_t/sqrt(R) = {computed * 1e3:.4g}",
            "fix the cell, or leave it empty to have it computed",
        )
    return computed


def _motor_from_row(row: CsvRow) -> MotorRecord:
    values = {
        field: row.number(column, per_si) for field, (column, per_si) in MOTOR_NUMBERS.items()
    }
    return MotorRecord(
        part_number=row.text("part_number"),
        name=row.text("name"),
        family=row.text("family", required=True),
        variant=row.text("variant"),
        motor_constant=_motor_constant(
            row, values["torque_constant"], values["terminal_resistance"]
        ),
        max_speed=row.number("max_speed_rpm", RPM),
        integrated_electronics=row.flag("integrated_electronics"),
        source=row.source(),
        source_kind=row.text("source_kind"),
        **values,
    )


def _ratio(row: CsvRow) -> float:
    """The exact ratio: maxon's fraction when given (checked against the decimal), else decimal."""
    decimal = row.number("ratio_absolute")
    fraction_text = row.text("ratio_absolute_fraction")
    if fraction_text.casefold() in MISSING:
        ratio = decimal
    else:
        try:
            ratio = float(Fraction(fraction_text))
        except (ValueError, ZeroDivisionError):
            problem = f"'{fraction_text}' is not a fraction like 91/6"
            raise row.error("ratio_absolute_fraction", problem) from None
        if math.isfinite(decimal) and abs(ratio - decimal) > RATIO_TOLERANCE * ratio:
            raise row.error("ratio_absolute", f"{decimal:g} disagrees with {fraction_text}")
    if math.isnan(ratio):
        raise row.error("ratio_absolute", "a value is required but the cell is empty")
    if ratio < 1.0:
        raise row.error("ratio_absolute", f"ratio {ratio:g} < 1", "give the reduction n >= 1")
    return ratio


def _stages(row: CsvRow) -> int | None:
    stages = row.number("stages")
    if math.isnan(stages):
        return None
    if stages < 1 or stages != int(stages):
        raise row.error("stages", f"'{row.raw('stages')}' is not a whole number >= 1")
    return int(stages)


def _efficiency(row: CsvRow) -> float:
    efficiency = row.number("max_efficiency_pct", 1e2)
    if not 0.0 < efficiency <= 1.0 and not math.isnan(efficiency):
        raise row.error("max_efficiency_pct", f"{efficiency * 100:g} % is outside (0, 100]")
    return efficiency


def _gearhead_from_row(row: CsvRow) -> GearheadRecord:
    values = {field: row.number(col, per_si) for field, (col, per_si) in GEARHEAD_NUMBERS.items()}
    ratio = _ratio(row)
    nominal = row.number("ratio")
    return GearheadRecord(
        part_number=row.text("part_number", required=True),
        name=row.text("name"),
        family=row.text("family", required=True),
        ratio=ratio,
        ratio_nominal=ratio if math.isnan(nominal) else nominal,
        stages=_stages(row),
        max_efficiency=_efficiency(row),
        max_input_speed_intermittent=row.number("max_intermittent_input_speed_rpm", RPM),
        compatible_motors=tuple(row.text(COMPATIBILITY_COLUMN).split()),
        source=row.source(),
        source_kind=row.text("source_kind"),
        **values,
    )


def _check_unique(entries: Iterable[tuple[Path, int, str]], kind: str) -> None:
    """Raise if two rows (in one file or two) share a non-empty part number."""
    seen: dict[str, tuple[Path, int]] = {}
    for path, number, part_number in entries:
        if not part_number:
            continue
        if part_number in seen:
            first_path, first_row = seen[part_number]
            raise CatalogueError(
                f"{kind} part number {part_number} appears twice: {first_path} row {first_row} "
                f"and {path} row {number} (column 'part_number')",
                hint="remove one of the rows, or give a user part its own part number",
            )
        seen[part_number] = (path, number)


def _read_motor_files(paths: Sequence[Path]) -> tuple[MotorRecord, ...]:
    rows = [row for path in paths for row in read_rows(path, MOTOR_REQUIRED)]
    records = [_motor_from_row(row) for row in rows]
    _check_unique(
        ((r.path, r.line, m.part_number) for r, m in zip(rows, records, strict=True)), "motor"
    )
    return tuple(records)


def _read_gearhead_files(paths: Sequence[Path]) -> tuple[GearheadRecord, ...]:
    rows = [row for path in paths for row in read_rows(path, GEARHEAD_REQUIRED)]
    records = [_gearhead_from_row(row) for row in rows]
    _check_unique(
        ((r.path, r.line, g.part_number) for r, g in zip(rows, records, strict=True)), "gearhead"
    )
    return tuple(records)


def load_motors(path: Path | str | None = None) -> tuple[MotorRecord, ...]:
    """Load a motor catalogue file (the bundled maxon EC flat file by default).

    Raises:
        CatalogueError: the file is missing or malformed (message names file, row and column).
    """
    return _read_motor_files([BUNDLED_MOTORS if path is None else Path(path)])


def load_gearheads(path: Path | str | None = None) -> tuple[GearheadRecord, ...]:
    """Load a gearhead catalogue file (the bundled maxon GP file by default).

    Raises:
        CatalogueError: the file is missing or malformed (message names file, row and column).
    """
    return _read_gearhead_files([BUNDLED_GEARHEADS if path is None else Path(path)])


def load_catalogue(
    motor_files: Sequence[Path | str] = (),
    gearhead_files: Sequence[Path | str] = (),
    *,
    include_bundled: bool = True,
) -> Catalogue:
    """Load the bundled catalogue merged with a user's extra files in the same format.

    Args:
        motor_files: Extra motor CSV files.
        gearhead_files: Extra gearhead CSV files.
        include_bundled: Start from the bundled maxon files.

    Raises:
        CatalogueError: a file is missing or malformed, or a part number appears twice (the
            message names both files and rows).
    """
    bundled_motors = [BUNDLED_MOTORS] if include_bundled else []
    bundled_gearheads = [BUNDLED_GEARHEADS] if include_bundled else []
    return Catalogue(
        motors=_read_motor_files(bundled_motors + [Path(p) for p in motor_files]),
        gearheads=_read_gearhead_files(bundled_gearheads + [Path(p) for p in gearhead_files]),
    )
