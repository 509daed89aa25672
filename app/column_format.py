"""Numbers in a printed table column share one precision, so the column reads and aligns
("0.5000" above "0.6724", not "0.5" above "0.6724"; "1.000" not "1").

A column gets `SIGNIFICANT` significant figures on its largest value and the same number of
decimals on every other value; a column spanning very small or very large magnitudes (residuals
next to errors) is written in scientific notation with one mantissa width.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

SIGNIFICANT = 4
"""Significant figures of a column's largest value."""
SCIENTIFIC_BELOW = 1e-3
"""A nonzero magnitude under this puts the column in scientific notation."""
SCIENTIFIC_FROM = 1e6
"""So does a magnitude from this up."""


def _is_float(value: Any) -> bool:
    return isinstance(value, float) and not isinstance(value, bool)


def column_spec(values: Sequence[Any]) -> str | None:
    """The format spec for the floats of one column (None: the column holds no float)."""
    magnitudes = [abs(v) for v in values if _is_float(v) and math.isfinite(v)]
    if not any(_is_float(v) for v in values):
        return None
    nonzero = [m for m in magnitudes if m > 0.0]
    if not nonzero:
        return ".0f"
    largest, smallest = max(nonzero), min(nonzero)
    if smallest < SCIENTIFIC_BELOW or largest >= SCIENTIFIC_FROM:
        return f".{SIGNIFICANT - 1}e"
    decimals = max(0, SIGNIFICANT - 1 - math.floor(math.log10(largest)))
    return f".{decimals}f"


def cell_text(value: Any, spec: str | None) -> str:
    """One cell: floats with the column's `spec`, "-" for missing or non-finite values."""
    if value is None or (_is_float(value) and not math.isfinite(value)):
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if _is_float(value) and spec is not None:
        return format(value, spec)
    if isinstance(value, tuple | list):
        return ", ".join(str(item) for item in value)
    return str(value)


def format_columns(rows: Sequence[Sequence[Any]]) -> list[list[str]]:
    """Every row's cells as text, each column of floats with its own precision."""
    if not rows:
        return []
    specs = [column_spec([row[k] for row in rows]) for k in range(len(rows[0]))]
    return [
        [cell_text(value, spec) for value, spec in zip(row, specs, strict=True)] for row in rows
    ]
