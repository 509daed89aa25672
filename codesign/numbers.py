"""Numbers as people read them in messages and tables: fixed notation, no exponents.

`f"{x:.3g}"` writes 1053 as `1.05e+03` and a ratio range as `3.5-6.29e+03`; these keep the
digits a reader compares and never print `-0`.
"""

from __future__ import annotations

import math


def fixed(value: float, digits: int = 3) -> str:
    """`value` with `digits` significant figures in fixed notation (1053 -> "1053", 0.01234 ->
    "0.0123"); large values keep all their integer digits; "-" for NaN, "inf" for infinities."""
    if math.isnan(value):
        return "-"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if value == 0.0:
        return "0"
    decimals = max(0, digits - 1 - math.floor(math.log10(abs(value))))
    text = f"{value:.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if float(text) == 0.0 else text


def fixed_range(low: float, high: float, digits: int = 3) -> str:
    """A range in fixed notation: "3.5 to 6290" (a hyphen would read as a minus sign)."""
    return f"{fixed(low, digits)} to {fixed(high, digits)}"


def signed_percent(share: float, decimals: int = 0) -> str:
    """A share as a signed percentage ("+25 %", "-3 %"), "0 %" for what rounds to zero (never
    "-0 %"); "-" for NaN."""
    if math.isnan(share):
        return "-"
    rounded = round(100.0 * share, decimals)
    if rounded == 0.0:
        return "0 %"
    return f"{rounded:+.{decimals}f} %"
