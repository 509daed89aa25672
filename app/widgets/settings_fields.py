"""The settings form's fields: how each reads from and writes to the session spec."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from app.formatting import parse_vector
from sessions import SessionSpec


def finite(text: str, *, minimum: float | None = None, strict: bool = True) -> float:
    """Parse a finite number, refusing NaN, infinities and values below `minimum`.

    Raises:
        ValueError: With a message for the user.
    """
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{text} is not a finite number")
    if minimum is not None and (value <= minimum if strict else value < minimum):
        raise ValueError(f"must be {'>' if strict else '>='} {minimum:g}, got {value:g}")
    return value


def integer(text: str, minimum: int) -> int:
    """Parse an integer >= `minimum`.

    Raises:
        ValueError: With a message for the user.
    """
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"{text!r} is not a whole number") from None
    if value < minimum:
        raise ValueError(f"must be >= {minimum}, got {value}")
    return value


def per_joint_value(text: str) -> float | tuple[float, ...]:
    """One number for every joint, or one per joint separated by commas."""
    values = parse_vector(text)
    if not values:
        raise ValueError("give a number, or one per joint")
    for value in values:
        finite(str(value), minimum=0.0)
    return values[0] if len(values) == 1 else values


def _per_joint_text(value: float | tuple[float, ...]) -> str:
    return ", ".join(f"{v:g}" for v in value) if isinstance(value, tuple) else f"{value:g}"


@dataclass(frozen=True)
class Field:
    """One form field: its id, label, how to show the spec's value and how to apply a new one."""

    key: str
    label: str
    """The label; `{solver}` in it names the session's solvers (`label_for`)."""
    read: Callable[[SessionSpec], str]
    write: Callable[[SessionSpec, str], SessionSpec]

    def label_for(self, spec: SessionSpec | None) -> str:
        """The label for `spec`: "fatrop max iterations" while fatrop runs every solve."""
        return self.label.format(solver=solvers_named(spec))


SOLVER_NAMES = {"ipopt": "IPOPT", "fatrop": "fatrop"}


def solvers_named(spec: SessionSpec | None) -> str:
    """The solvers `spec` runs ("fatrop", "IPOPT", "fatrop/IPOPT"; "Solver" without a spec)."""
    if spec is None:
        return "Solver"
    used = (spec.solver.codesign_solver, spec.solver.fixed_design_solver)
    return "/".join(SOLVER_NAMES.get(name, name) for name in dict.fromkeys(used))


def _section(name: str, **changes: Any) -> Callable[[SessionSpec], SessionSpec]:
    def apply(spec: SessionSpec) -> SessionSpec:
        return dataclasses.replace(
            spec, **{name: dataclasses.replace(getattr(spec, name), **changes)}
        )

    return apply


def _set(section: str, attribute: str, parse: Callable[[str], Any]) -> Callable:
    return lambda spec, text: _section(section, **{attribute: parse(text)})(spec)


def _bound(section: str, attribute: str, side: int, parse: Callable[[str], float]) -> Callable:
    def write(spec: SessionSpec, text: str) -> SessionSpec:
        pair = list(getattr(getattr(spec, section), attribute))
        pair[side] = parse(text)
        return _section(section, **{attribute: (pair[0], pair[1])})(spec)

    return write


def _positive(text: str) -> float:
    return finite(text, minimum=0.0)


def _non_negative(text: str) -> float:
    return finite(text, minimum=0.0, strict=False)


def _name(text: str) -> str:
    if not text.strip():
        raise ValueError("the session needs a name")
    return text.strip()


FIELDS: tuple[Field, ...] = (
    Field(
        "name", "Session name", lambda s: s.name, lambda s, t: dataclasses.replace(s, name=_name(t))
    ),
    Field(
        "w_t",
        "w_t, J/s (duration)",
        lambda s: f"{s.weights.w_t:g}",
        _set("weights", "w_t", _positive),
    ),
    Field(
        "w_pos",
        "w_pos, J/m² (position)",
        lambda s: f"{s.weights.w_pos:g}",
        _set("weights", "w_pos", _positive),
    ),
    Field(
        "points",
        "N_p, points per task",
        lambda s: str(s.transcription.points),
        _set("transcription", "points", lambda t: integer(t, 3)),
    ),
    Field(
        "initial_duration",
        "Initial T, s",
        lambda s: f"{s.transcription.initial_duration:g}",
        _set("transcription", "initial_duration", _positive),
    ),
    Field(
        "duration_min",
        "T min, s",
        lambda s: f"{s.transcription.duration_bounds[0]:g}",
        _bound("transcription", "duration_bounds", 0, _positive),
    ),
    Field(
        "duration_max",
        "T max, s",
        lambda s: f"{s.transcription.duration_bounds[1]:g}",
        _bound("transcription", "duration_bounds", 1, _positive),
    ),
    Field(
        "power_smoothing",
        "Power smoothing, W",
        lambda s: f"{s.transcription.power_smoothing:g}",
        _set("transcription", "power_smoothing", _positive),
    ),
    Field(
        "initial_motor_mass",
        "Initial motor mass, kg",
        lambda s: _per_joint_text(s.design.initial_motor_mass),
        _set("design", "initial_motor_mass", per_joint_value),
    ),
    Field(
        "initial_gear_ratio",
        "Initial gear ratio",
        lambda s: _per_joint_text(s.design.initial_gear_ratio),
        _set("design", "initial_gear_ratio", per_joint_value),
    ),
    Field(
        "mass_min",
        "Motor mass min, kg",
        lambda s: f"{s.design.motor_mass_bounds[0]:g}",
        _bound("design", "motor_mass_bounds", 0, _positive),
    ),
    Field(
        "mass_max",
        "Motor mass max, kg",
        lambda s: f"{s.design.motor_mass_bounds[1]:g}",
        _bound("design", "motor_mass_bounds", 1, _positive),
    ),
    Field(
        "ratio_min",
        "Gear ratio min",
        lambda s: f"{s.design.gear_ratio_bounds[0]:g}",
        _bound("design", "gear_ratio_bounds", 0, _positive),
    ),
    Field(
        "ratio_max",
        "Gear ratio max",
        lambda s: f"{s.design.gear_ratio_bounds[1]:g}",
        _bound("design", "gear_ratio_bounds", 1, _positive),
    ),
    Field(
        "payload_mass",
        "Payload mass, kg",
        lambda s: f"{s.robot.payload_mass:g}",
        _set("robot", "payload_mass", _non_negative),
    ),
    Field(
        "max_iter",
        "{solver} max iterations",
        lambda s: str(s.solver.max_iter),
        _set("solver", "max_iter", lambda t: integer(t, 1)),
    ),
    Field(
        "tol", "{solver} tolerance", lambda s: f"{s.solver.tol:g}", _set("solver", "tol", _positive)
    ),
)
