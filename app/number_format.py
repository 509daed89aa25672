"""Numbers in log lines: a dash where a solver does not report a value (NaN)."""

from __future__ import annotations

import math


def number(value: float, spec: str) -> str:
    """`format(value, spec)`, or a dash of the same width when the value is NaN.

    fatrop does not expose its dual infeasibility, barrier parameter or step, so its iteration
    reports carry NaN there; "nan" in a log reads like a failure, a dash does not.
    """
    text = format(value, spec)
    if not math.isnan(value):
        return text
    width = len(text)
    return "-".rjust(width)
