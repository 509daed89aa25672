"""Bill of materials: the catalogue parts of ranked candidates as CSV.

One row per joint per candidate, then one totals row per candidate whose mass cells hold the
summed motor and gearhead masses and whose quantity is the number of actuators. The last four
columns are the motor's maximum winding temperature (catalogue) and, for a re-optimised
candidate, its predicted peak and steady winding temperature over the tasks repeated as a duty
cycle and the share of the allowed rise left (`codesign.model.thermal`); a cell is empty when the
figure is not known. Text cells that a
spreadsheet would run as a formula (starting with ``=``, ``+``, ``-``, ``@``, a tab or a carriage
return) get a leading single quote; a plain negative number stays a number.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Sequence
from pathlib import Path

from codesign.errors import CodesignError
from codesign.files import write_text_atomically
from codesign.model.thermal import WindingTemperature
from codesign.selection.candidates import Candidate

BOM_COLUMNS: tuple[str, ...] = (
    "rank",
    "joint",
    "motor_part_number",
    "motor_name",
    "gearhead_part_number",
    "gearhead_name",
    "gear_ratio",
    "motor_mass_kg",
    "gearhead_mass_kg",
    "quantity",
    "motor_source",
    "gearhead_source",
    "max_winding_temperature_C",
    "peak_winding_temperature_C",
    "steady_winding_temperature_C",
    "thermal_margin_pct",
)
TOTAL_LABEL = "total"
"""The `joint` cell of a candidate's totals row."""

_FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")
_PLAIN_NUMBER = re.compile(r"-?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def spreadsheet_safe(text: str) -> str:
    """`text`, prefixed with ``'`` if a spreadsheet would read it as a formula."""
    if text.startswith(_FORMULA_STARTS) and not _PLAIN_NUMBER.fullmatch(text):
        return "'" + text
    return text


def _number(value: float) -> str:
    return format(value, ".10g")


def _candidate_rows(candidate: Candidate, joint_names: Sequence[str] | None) -> list[list[str]]:
    rank = "" if candidate.rank is None else str(candidate.rank)
    rows = []
    temperatures = candidate.temperatures
    for part in candidate.parts:
        joint = joint_names[part.joint] if joint_names is not None else f"joint {part.joint + 1}"
        motor, gearhead = part.motor, part.gearhead
        text = [joint, motor.part_number, motor.name, gearhead.part_number, gearhead.name]
        numbers = [_number(gearhead.ratio), _number(motor.mass), _number(gearhead.mass), "1"]
        sources = [motor.source, gearhead.source]
        safe = [spreadsheet_safe(cell) for cell in text]
        thermal = _thermal_cells(
            motor.max_winding_temperature,
            temperatures[part.joint] if part.joint < len(temperatures) else None,
        )
        rows.append(
            [rank, *safe, *numbers, *(spreadsheet_safe(cell) for cell in sources), *thermal]
        )
    motor_mass = sum(part.motor.mass for part in candidate.parts)
    gearhead_mass = sum(part.gearhead.mass for part in candidate.parts)
    totals = [rank, TOTAL_LABEL, "", "", "", "", "", _number(motor_mass), _number(gearhead_mass)]
    rows.append([*totals, str(len(candidate.parts)), "", "", "", "", "", ""])
    return rows


def _thermal_cells(limit: float, temperature: WindingTemperature | None) -> list[str]:
    """Max, peak and steady winding temperature (degC) and the thermal margin (%)."""
    known = [limit]
    if temperature is not None:
        known += [temperature.peak, temperature.steady, 100.0 * temperature.margin]
    cells = [_number(v) if math.isfinite(v) else "" for v in known]
    return cells + [""] * (4 - len(cells))


def bom_csv(candidates: Sequence[Candidate], *, joint_names: Sequence[str] | None = None) -> str:
    """The bill of materials of `candidates` as CSV text (header first, ``\\n`` line ends).

    Args:
        candidates: Candidates in the order to list them (usually ranked).
        joint_names: Name per joint index; ``None`` writes ``joint 1``, ``joint 2``, ...
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(BOM_COLUMNS)
    for candidate in candidates:
        writer.writerows(_candidate_rows(candidate, joint_names))
    return buffer.getvalue()


def write_bom(
    candidates: Sequence[Candidate],
    path: Path | str,
    *,
    joint_names: Sequence[str] | None = None,
) -> Path:
    """Write `bom_csv` to `path` atomically (`codesign.files.write_text_atomically`).

    Raises:
        CodesignError: the file cannot be written (names the path).
    """
    path = Path(path)
    text = bom_csv(candidates, joint_names=joint_names)
    try:
        write_text_atomically(path, text)
    except OSError as error:
        raise CodesignError(
            f"cannot write the bill of materials to {path}: {error.strerror or error}",
            hint="check that the folder exists and is writable",
        ) from None
    return path
