"""What two stored runs were started with, key by key: every setting that differs (payload,
bounds, motor families, tasks, solver) and the catalogue parts each run selected.

The session snapshots the store keeps are compared as TOML data, so a key reads as it does in the
session file (``robot.payload_mass``, ``tasks.list[2].target``); the History comparison lists
these beside the results (`sessions.runs.run_records.compare_runs`).
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from typing import Any

from sessions.store_records import StoredRun

SHOWN_APART = frozenset({"robot.urdf", "transcription.points", "weights.w_t", "name"})
"""Keys the comparison has rows of their own for (robot, N_p, w_t) or that are not settings."""
NOT_SET = "(not set)"
"""A key one run's session has and the other's does not."""


def _flat(data: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Dotted keys to values; a list of tables by index (``tasks.list[0].target``)."""
    flat: dict[str, Any] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(_flat(value, f"{name}."))
        elif isinstance(value, list) and value and all(isinstance(v, Mapping) for v in value):
            for index, item in enumerate(value):
                flat.update(_flat(item, f"{name}[{index}]."))
            flat[f"{name} (count)"] = len(value)
        else:
            flat[name] = value
    return flat


def _settings(spec_toml: str) -> dict[str, Any]:
    try:
        return _flat(tomllib.loads(spec_toml))
    except tomllib.TOMLDecodeError:
        return {}


def _text(value: Any) -> Any:
    """Numbers stay numbers (the comparison gives their change); the rest as TOML reads."""
    if isinstance(value, bool) or value is None:
        return "true" if value is True else "false" if value is False else NOT_SET
    if isinstance(value, int | float):
        return value
    if isinstance(value, list):
        return "[" + ", ".join(str(item) for item in value) + "]" if value else "[] (none)"
    return str(value).strip()


def setting_differences(first_toml: str, second_toml: str) -> list[tuple[str, object, object]]:
    """(key, first value, second value) for every session setting the two texts differ in, in
    the first text's order (then the second's new keys); comments and formatting ignored."""
    first, second = _settings(first_toml), _settings(second_toml)
    keys = [*first, *(key for key in second if key not in first)]
    return [
        (key, _text(first.get(key)), _text(second.get(key)))
        for key in keys
        if key not in SHOWN_APART and first.get(key) != second.get(key)
    ]


def selected_parts(run: StoredRun) -> dict[str, str]:
    """Joint to "motor + gearhead" of the run's rank 1 selection (empty: no candidate)."""
    stage = next((s for s in run.stages if s.name == "select"), None)
    ranked = stage.summary.get("ranked", []) if stage is not None else []
    if not ranked:
        return {}
    return {
        str(part["joint"]): f"{part['motor']} + {part['gearhead']}"
        for part in ranked[0].get("parts", [])
    }


def parts_rows(first: StoredRun, second: StoredRun) -> list[tuple[str, object, object]]:
    """(joint: selected parts, first, second) per joint either run selected parts for."""
    a, b = selected_parts(first), selected_parts(second)
    joints = [*a, *(joint for joint in b if joint not in a)]
    none = "no candidate"
    return [
        (f"{joint}: selected parts", a.get(joint, none), b.get(joint, none)) for joint in joints
    ]
