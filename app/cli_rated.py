"""The batch ranking's designs re-optimised under their own ratings (issue 24 item 2): which
joints' pairs each ranked design re-optimised under its parts' ratings (a column of the
ranking), and what that cost (a table: the re-optimised motion against the co-design's motion
run on the same parts, task means). Read from the summary's `selection` rows
(`sessions.runs.rated_rows.rated_extras`); numbers in fixed notation with their units."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

REOPTIMISED_HEADER = "re-optimised"
"""The ranking column: the joints whose pair was re-optimised under its ratings ("-": none)."""
RATED_TITLE = "Re-optimised under their ratings: change against the co-design's motion"
"""Title of the cost table (the co-design's motion run on the same parts; task means)."""
RATED_MARK = "*"
"""Marks a re-optimised pair in the parts tables (where the ranking has no room for the
column, at 80 columns)."""
RATED_HEADER = ["rank", "joints re-optimised", "energy change [J]", "duration change [s]"]
DECIMALS = 3
"""Decimals of the changes (mJ and ms: what a rating costs is rarely below that)."""


def recorded(selection: Sequence[Mapping[str, Any]]) -> bool:
    """Whether the summary records the re-optimisation (runs before it did not)."""
    return any("reoptimised_under_ratings" in entry for entry in selection)


def reoptimised_joints(entry: Mapping[str, Any]) -> str:
    """The joints of `entry` whose pair was re-optimised under its ratings, or "-"."""
    reasons = entry.get("reoptimised_under_ratings") or []
    joints = dict.fromkeys(str(reason).split(":", 1)[0] for reason in reasons)
    return ", ".join(joints) or "-"


def marker(entry: Mapping[str, Any], part: Mapping[str, Any]) -> str:
    """`RATED_MARK` when `part`'s pair in ranked design `entry` was re-optimised, else ""."""
    reasons = entry.get("reoptimised_under_ratings") or []
    joints = {str(reason).split(":", 1)[0] for reason in reasons}
    return RATED_MARK if part["joint"] in joints else ""


def signed_fixed(value: Any, decimals: int = DECIMALS) -> str:
    """`value` signed in fixed notation ("+0.310", "-0.028"; "0.000", never "-0.000");
    "-" when missing or not finite."""
    if not isinstance(value, int | float) or not math.isfinite(value):
        return "-"
    text = f"{value:+.{decimals}f}"
    return text[1:] if float(text) == 0.0 else text


def rated_rows(selection: Sequence[Mapping[str, Any]], *, formatted: bool) -> list[list[Any]]:
    """One row per design of `selection` with a pair re-optimised under its ratings: rank,
    joints, energy and duration change (formatted for a table, else full-precision floats)."""
    rows = []
    for entry in selection:
        if not entry.get("reoptimised_under_ratings"):
            continue
        energy = entry.get("ratings_energy_change_J")
        duration = entry.get("ratings_duration_change_s")
        if formatted:
            energy, duration = signed_fixed(energy), signed_fixed(duration)
        rank = str(entry["rank"]) if formatted else entry["rank"]
        rows.append([rank, reoptimised_joints(entry), energy, duration])
    return rows
