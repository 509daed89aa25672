"""Number formatting for tables and labels (presentation only)."""

from __future__ import annotations

import math
from collections.abc import Iterable

from codesign.numbers import fixed, signed_percent

__all__ = ["counted", "fixed", "number", "parse_vector", "percent_change", "vector"]


def number(value: float | None, digits: int = 4) -> str:
    """A compact number: `digits` significant figures, "-" for None or NaN."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    return f"{value:.{digits}g}"


def counted(count: int, noun: str) -> str:
    """`count` and `noun`, plural unless one: "1 point", "2 points", "0 points"."""
    return f"{count} {noun}{'' if count == 1 else 's'}"


def vector(values: Iterable[float], digits: int = 3) -> str:
    """Comma-separated numbers, e.g. "0.1, -0.25, 1.3"."""
    return ", ".join(f"{float(v):.{digits}g}" for v in values)


def parse_vector(text: str, length: int | None = None) -> tuple[float, ...]:
    """Parse comma- or space-separated numbers; checks the count when `length` is given.

    Raises:
        ValueError: A value is not a number, or the count is wrong.
    """
    parts = [part for part in text.replace(",", " ").split() if part]
    values = tuple(float(part) for part in parts)
    if length is not None and len(values) != length:
        raise ValueError(f"expected {length} numbers, got {len(values)}")
    return values


def percent_change(value: float, reference: float) -> str:
    """Relative change of `value` against `reference`, e.g. "-23%"."""
    if not reference or math.isnan(reference) or math.isnan(value):
        return "-"
    return signed_percent((value - reference) / abs(reference)).replace(" ", "")
