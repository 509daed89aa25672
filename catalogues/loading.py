"""Load and validate the motor and gearhead catalogue CSV files.

The bundled files live in ``catalogues/data`` (provenance in ``data/SOURCES.md`` and
``data/SOURCES-all-motors.md``); a user may add files in the same format
(``catalogues/FORMAT.md``).

The bundled motors are two files: the EC flat file (the paper's data, 46 rows from several
sources) and the full maxon range (640 rows, 56 families, `BUNDLED_RANGE_MOTORS`). The range
file repeats the 26 EC flat rows of maxon's pages; those rows are checked cell by cell against
the EC flat file (all columns but ``notes``) and loaded once, from the EC flat file. Rows of the
range file that repeat one winding (family, U, K_t, R) share a `MotorRecord.winding` key, so the
regressions count each winding once. The bundled catalogue's `Catalogue.default_families` are
the EC flat file's families: a session that names no family is fitted and selected as before.

Every problem with a file raises `CatalogueError` naming the file, the row (the line number a
spreadsheet shows: the header is row 1, the first data row is row 2) and the column. A user's
file of either kind is told apart by its header (`file_kind`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from fractions import Fraction
from pathlib import Path

from catalogues.csv_rows import MISSING, CsvRow, read_header, read_rows
from catalogues.errors import CatalogueError
from catalogues.file_kind import FileKind, KindDecision, decide_kind, declared
from catalogues.records import Catalogue, GearheadRecord, MotorRecord

__all__ = ["CsvRow", "file_kind", "load_catalogue", "load_gearheads", "load_motors", "read_rows"]

DATA_DIR = Path(__file__).resolve().parent / "data"
BUNDLED_MOTORS = DATA_DIR / "maxon_ec_flat_motors.csv"
BUNDLED_GEARHEADS = DATA_DIR / "maxon_gp_gearheads.csv"
BUNDLED_RANGE_MOTORS = DATA_DIR / "maxon_motors.csv"
"""Every maxon motor family of the archived product pages (see ``SOURCES-all-motors.md``)."""
BUNDLED_COMPATIBILITY = DATA_DIR / "maxon_motor_gearhead_compatibility.csv"
"""maxon's motor -> GP gearhead pairs for the range file's motors."""
COMPATIBILITY_REQUIRED = ("motor_part_number", "gearhead_part_number")
REPEATED_ROW_IGNORED = frozenset({"notes"})
"""Columns allowed to differ between a range row and the EC flat row it repeats."""
WINDING_COLUMNS = (
    "family",
    "nominal_voltage_V",
    "torque_constant_mNm_per_A",
    "terminal_resistance_ohm",
)
"""The cells that identify one winding in the range file."""

RPM = 60.0 / (2.0 * math.pi)
"""rpm per rad/s."""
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
MOTOR_THERMAL: dict[str, tuple[str, float]] = {
    "thermal_resistance_winding_housing": ("thermal_resistance_winding_housing_K_per_W", 1.0),
    "thermal_resistance_housing_ambient": ("thermal_resistance_housing_ambient_K_per_W", 1.0),
    "thermal_time_constant_winding": ("thermal_time_constant_winding_s", 1.0),
    "thermal_time_constant_motor": ("thermal_time_constant_motor_s", 1.0),
    "max_winding_temperature": ("max_winding_temperature_C", 1.0),
}
"""Optional motor columns of the thermal check (`codesign.model.thermal`); NaN when absent.
The maximum winding temperature stays in degrees Celsius, as maxon gives it."""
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

SHARED_COLUMNS = frozenset({"part_number", "name", "family", "mass_g", "source", "source_kind"})
MOTOR_ONLY_COLUMNS = tuple(
    column
    for column in (
        *MOTOR_REQUIRED,
        "max_speed_rpm",
        *(column for column, _ in MOTOR_THERMAL.values()),
        MOTOR_CONSTANT_COLUMN,
        "variant",
    )
    if column not in SHARED_COLUMNS
)
"""Columns that mark a file as a motor file (`catalogues.file_kind`)."""
GEARHEAD_ONLY_COLUMNS = tuple(
    column
    for column in (
        *GEARHEAD_REQUIRED,
        "ratio",
        "ratio_absolute_fraction",
        "max_intermittent_input_speed_rpm",
        COMPATIBILITY_COLUMN,
    )
    if column not in SHARED_COLUMNS
)
"""Columns that mark a file as a gearhead file."""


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


def _motor_from_row(row: CsvRow, *, winding: bool = False) -> MotorRecord:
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
        winding=_winding_key(row) if winding else "",
        **values,
        **{field: row.number(column, per_si) for field, (column, per_si) in MOTOR_THERMAL.items()},
    )


def _winding_key(row: CsvRow) -> str:
    """``family|U|K_t|R`` as written; the row's own part number when K_t or R is missing.

    Never empty: an empty key marks a row of the default files (`load_catalogue`).
    """
    cells = [row.raw(column) for column in WINDING_COLUMNS]
    if any(cell.casefold() in MISSING for cell in cells[2:]):
        return f"part|{row.raw('part_number')}|row {row.line}"
    return "|".join([cells[0].casefold(), *cells[1:]])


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


def _read_motor_files(
    paths: Sequence[Path],
    kinds: Sequence[KindDecision] | None = None,
    *,
    with_range: bool = False,
) -> tuple[MotorRecord, ...]:
    """Motors of the files, in order; `with_range` appends the range file's new rows (which
    carry a `MotorRecord.winding` key)."""
    kinds = kinds or [declared(FileKind.MOTOR)] * len(paths)
    rows = [
        row
        for path, kind in zip(paths, kinds, strict=True)
        for row in read_rows(path, MOTOR_REQUIRED, kind=kind)
    ]
    records = [_motor_from_row(row) for row in rows]
    if with_range:
        extra = _new_range_rows()
        rows += extra
        records += [_motor_from_row(row, winding=True) for row in extra]
    _check_unique(
        ((r.path, r.line, m.part_number) for r, m in zip(rows, records, strict=True)), "motor"
    )
    return tuple(records)


def _new_range_rows() -> list[CsvRow]:
    """The range file's rows that no bundled EC flat row already holds.

    A range row whose part number the EC flat file has must repeat that row in every column but
    `REPEATED_ROW_IGNORED`; the copy is dropped so the part loads once.

    Raises:
        CatalogueError: A repeated row differs (naming both files, rows and the column).
    """
    ec_flat = read_rows(BUNDLED_MOTORS, MOTOR_REQUIRED, kind=declared(FileKind.MOTOR))
    bundled = {row.raw("part_number"): row for row in ec_flat}
    new = []
    for row in read_rows(BUNDLED_RANGE_MOTORS, MOTOR_REQUIRED, kind=declared(FileKind.MOTOR)):
        first = bundled.get(row.raw("part_number"))
        if first is None:
            new.append(row)
            continue
        for column in sorted((row.cells.keys() | first.cells.keys()) - REPEATED_ROW_IGNORED):
            if row.raw(column) != first.raw(column):
                raise row.error(
                    column,
                    f"'{row.raw(column)}' differs from '{first.raw(column)}' in "
                    f"{first.path} row {first.line}, which holds the same part",
                    "the two bundled motor files must agree on a part they both list",
                )
    return new


def _read_compatibility(
    path: Path, motors: Sequence[MotorRecord], gearheads: Sequence[GearheadRecord]
) -> frozenset[tuple[str, str]]:
    """(motor, gearhead) part-number pairs of a compatibility file, both parts checked.

    Raises:
        CatalogueError: A row names a part the catalogue lacks (file, row and column).
    """
    motor_numbers = {m.part_number for m in motors}
    gearhead_numbers = {g.part_number for g in gearheads}
    pairs = set()
    for row in read_rows(path, COMPATIBILITY_REQUIRED):
        motor = row.text("motor_part_number", required=True)
        gearhead = row.text("gearhead_part_number", required=True)
        for column, value, known in (
            ("motor_part_number", motor, motor_numbers),
            ("gearhead_part_number", gearhead, gearhead_numbers),
        ):
            if value not in known:
                raise row.error(column, f"no part {value} in the catalogue's files")
        pairs.add((motor, gearhead))
    return frozenset(pairs)


def _read_gearhead_files(
    paths: Sequence[Path], kinds: Sequence[KindDecision] | None = None
) -> tuple[GearheadRecord, ...]:
    kinds = kinds or [declared(FileKind.GEARHEAD)] * len(paths)
    rows = [
        row
        for path, kind in zip(paths, kinds, strict=True)
        for row in read_rows(path, GEARHEAD_REQUIRED, kind=kind)
    ]
    records = [_gearhead_from_row(row) for row in rows]
    _check_unique(
        ((r.path, r.line, g.part_number) for r, g in zip(rows, records, strict=True)), "gearhead"
    )
    return tuple(records)


def file_kind(path: Path | str) -> KindDecision:
    """Whether a catalogue CSV file lists motors or gearheads, decided by its header.

    Raises:
        CatalogueError: The file cannot be read, or its header fits neither kind (or both).
    """
    path = Path(path)
    return decide_kind(path, read_header(path), MOTOR_ONLY_COLUMNS, GEARHEAD_ONLY_COLUMNS)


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
    extra_files: Sequence[Path | str] = (),
    include_bundled: bool = True,
) -> Catalogue:
    """Load the bundled catalogue merged with a user's extra files in the same format.

    Args:
        motor_files: Extra motor CSV files.
        gearhead_files: Extra gearhead CSV files.
        extra_files: Extra CSV files of either kind, told apart by `file_kind`.
        include_bundled: Start from the bundled maxon files (EC flat, the full range, GP
            gearheads and their compatibility).

    Raises:
        CatalogueError: a file is missing or malformed, or a part number appears twice (the
            message names both files and rows).
    """
    key = _load_key(motor_files, gearhead_files, extra_files, include_bundled)
    if key is not None and key in _LOADED:
        return _LOADED[key]
    catalogue = _load_catalogue(motor_files, gearhead_files, extra_files, include_bundled)
    if key is not None:
        if len(_LOADED) >= _LOADED_LIMIT:
            _LOADED.pop(next(iter(_LOADED)))
        _LOADED[key] = catalogue
    return catalogue


_LoadKey = tuple[object, ...]
_LOADED: dict[_LoadKey, Catalogue] = {}
"""Catalogues already read in this process, by their files' names, sizes and mtimes.

A run or a study reads the same files for every stage and point (0.16 s each with the full
maxon range); a `Catalogue` is frozen, so handing the same one out again is safe, and a file
edited since is read again because its size or mtime changed."""
_LOADED_LIMIT = 4


def _load_key(
    motor_files: Sequence[Path | str],
    gearhead_files: Sequence[Path | str],
    extra_files: Sequence[Path | str],
    include_bundled: bool,
) -> _LoadKey | None:
    """The cache key of a load, or None when a file cannot be stat'ed (the load then reports
    it)."""
    bundled = (
        (BUNDLED_MOTORS, BUNDLED_RANGE_MOTORS, BUNDLED_GEARHEADS, BUNDLED_COMPATIBILITY)
        if include_bundled
        else ()
    )
    stamps: list[object] = [include_bundled]
    for group in (motor_files, gearhead_files, extra_files, bundled):
        for path in map(Path, group):
            try:
                stat = path.stat()
            except OSError:
                return None
            stamps.append((str(path.resolve()), stat.st_size, stat.st_mtime_ns))
        stamps.append("|")  # a file moved from one argument to another is another load
    return tuple(stamps)


def _load_catalogue(
    motor_files: Sequence[Path | str],
    gearhead_files: Sequence[Path | str],
    extra_files: Sequence[Path | str],
    include_bundled: bool,
) -> Catalogue:
    motors = [(path, declared(FileKind.MOTOR)) for path in map(Path, motor_files)]
    gearheads = [(path, declared(FileKind.GEARHEAD)) for path in map(Path, gearhead_files)]
    for path in map(Path, extra_files):
        decision = file_kind(path)
        (motors if decision.kind is FileKind.MOTOR else gearheads).append((path, decision))
    if include_bundled:
        motors.insert(0, (BUNDLED_MOTORS, declared(FileKind.MOTOR)))
        gearheads.insert(0, (BUNDLED_GEARHEADS, declared(FileKind.GEARHEAD)))
    motor_records = _read_motor_files(
        [p for p, _ in motors], [k for _, k in motors], with_range=include_bundled
    )
    gearhead_records = _read_gearhead_files([p for p, _ in gearheads], [k for _, k in gearheads])
    if not include_bundled:
        return Catalogue(motors=motor_records, gearheads=gearhead_records)
    default = tuple(dict.fromkeys(m.family for m in motor_records if not m.winding))
    return Catalogue(
        motors=motor_records,
        gearheads=gearhead_records,
        compatible_pairs=_read_compatibility(
            BUNDLED_COMPATIBILITY, motor_records, gearhead_records
        ),
        default_families=default,
    )
