"""The columns of the catalogue files and how one CSV row becomes a motor or gearhead record.

Catalogue units (g, mNm, rpm, g cm^2) are converted to SI here, once; `catalogues.loading`
reads whole files with these and checks them against each other.
"""

from __future__ import annotations

import math
import re
from fractions import Fraction

from catalogues.csv_rows import MISSING, CsvRow
from catalogues.records import GearheadRecord, MotorRecord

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

PHYSICAL_MAXIMA: dict[str, float] = {
    "nominal_voltage_V": 1_000.0,
    "mass_g": 1e6,
    "no_load_speed_rpm": 1e6,
    "max_speed_rpm": 1e6,
    "max_continuous_input_speed_rpm": 1e6,
    "max_intermittent_input_speed_rpm": 1e6,
    "max_winding_temperature_C": 1_000.0,
    "stages": 20.0,
}
"""Cell values above which a row is refused, in the column's unit: far beyond any robot actuator
(maxon's windings go to 48 V, its speeds to 100,000 rpm), so a value above one is a typo or a
unit slip, not a part."""
STRICTLY_POSITIVE = ("nominal_voltage_V", "torque_constant_mNm_per_A")
"""Cells that are refused at 0 when given (a motor has a voltage and a torque constant)."""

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


def check_physical(row: CsvRow) -> None:
    """Refuse a given cell outside its physical range (`PHYSICAL_MAXIMA`, `STRICTLY_POSITIVE`);
    the message names the row and column. Negative values are refused as they are read."""
    for column, highest in PHYSICAL_MAXIMA.items():
        value = row.number(column)
        if value > highest:
            raise row.error(
                column,
                f"{row.raw(column)} is physically impossible (above {highest:g})",
                "check the value and its unit (see catalogues/FORMAT.md)",
            )
    for column in STRICTLY_POSITIVE:
        if row.number(column) == 0.0:
            raise row.error(
                column, "0 is physically impossible", "give the value, or leave it empty"
            )


def motor_from_row(row: CsvRow, *, winding: bool = False) -> MotorRecord:
    check_physical(row)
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


FRACTION = re.compile(r"\s*\d{1,15}\s*(/\s*\d{1,15}\s*)?")
"""A gear ratio as maxon writes it: 91/6, 91125/1331, or a whole number."""


def _ratio(row: CsvRow) -> float:
    """The exact ratio: maxon's fraction when given (checked against the decimal), else decimal."""
    decimal = row.number("ratio_absolute")
    fraction_text = row.text("ratio_absolute_fraction")
    if fraction_text.casefold() in MISSING:
        ratio = decimal
    else:
        # Whole numbers of at most 15 digits: Fraction("1e309") overflows float(), and
        # Fraction("1e999999999") would build a billion-digit integer first.
        if not FRACTION.fullmatch(fraction_text):
            problem = f"'{fraction_text}' is not a fraction like 91/6"
            raise row.error("ratio_absolute_fraction", problem)
        try:
            ratio = float(Fraction(fraction_text.replace(" ", "")))
        except ZeroDivisionError:
            problem = f"'{fraction_text}' divides by zero"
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


def gearhead_from_row(row: CsvRow) -> GearheadRecord:
    check_physical(row)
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
