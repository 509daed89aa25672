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

from collections.abc import Iterable, Sequence
from pathlib import Path

from catalogues.csv_rows import CsvRow, read_header, read_rows
from catalogues.errors import CatalogueError
from catalogues.file_kind import FileKind, KindDecision, decide_kind, declared
from catalogues.records import Catalogue, GearheadRecord, MotorRecord
from catalogues.row_records import (
    GEARHEAD_ONLY_COLUMNS,
    GEARHEAD_REQUIRED,
    MOTOR_ONLY_COLUMNS,
    MOTOR_REQUIRED,
    gearhead_from_row,
    motor_from_row,
)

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
    records = [motor_from_row(row) for row in rows]
    if with_range:
        extra = _new_range_rows()
        rows += extra
        records += [motor_from_row(row, winding=True) for row in extra]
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
    records = [gearhead_from_row(row) for row in rows]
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
