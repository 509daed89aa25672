"""Refusals in the Settings view's words: the session keys of the engine's checks named by the
fields a user edits ("Initial gear ratio 15", not "design.initial_gear_ratio [15.0, 15.0,
15.0]"); the session file's keys stay in batch messages and in the file's own errors."""

from __future__ import annotations

import re

FIELD_NAMES = {
    "design.initial_gear_ratio": "Initial gear ratio",
    "design.initial_motor_mass": "Initial motor mass",
    "design.motor_mass_bounds min": "Motor mass min",
    "design.motor_mass_bounds max": "Motor mass max",
    "design.motor_mass_bounds": "Motor mass min/max",
    "design.gear_ratio_bounds min": "Gear ratio min",
    "design.gear_ratio_bounds max": "Gear ratio max",
    "design.gear_ratio_bounds": "Gear ratio min/max",
    "transcription.duration_bounds": "T min/max",
    "transcription.initial_duration": "Initial T",
    "transcription.points": "N_p",
    "duration_bounds": "T min/max",
}
"""Session keys the Settings fields edit, by the fields' names (longest keys first in use)."""

_SAME_VALUES = re.compile(r"\[(-?[\d.e+-]+)(?:, \1)+\]")
"""A per-joint list whose entries are all one value (the Settings field holds one)."""


def in_field_terms(message: str) -> str:
    """`message` with the session keys the fields edit named as the fields, and a per-joint list
    of one value written as that value."""
    for key in sorted(FIELD_NAMES, key=len, reverse=True):
        message = re.sub(rf"(?<![\w.]){re.escape(key)}\b", FIELD_NAMES[key], message)
    return _SAME_VALUES.sub(lambda match: f"{float(match.group(1)):g}", message)
