"""How close a motor + gearhead pair comes to each of its catalogue limits at one joint.

Every check of component selection is one `CheckMargin`: the value the joint loads ask for, the
catalogue limit, and the margin ``(limit - value) / (limit - reference)`` as a share of the
limit (negative: exceeded). The reference is zero for torques, speeds, power and the voltage
envelope; for the winding temperature it is the ambient, so the margin is the share of the
allowed temperature rise left. A limit the catalogue does not give is not checked (margin NaN).
The motor values use the actuation model's own formulas (`codesign.model.actuation`), the ones
the NLP constrains; the temperature comes from `codesign.model.thermal`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from catalogues.records import GearheadRecord, MotorRecord
from codesign.model.actuation import (
    back_emf_torque,
    electrical_power,
    peak_motor_torque,
)
from codesign.model.thermal import DutyCycle, ThermalNetwork, WindingTemperature
from codesign.model.thermal import winding_temperature as network_temperature
from codesign.selection.loads import JointLoads
from codesign.selection.static_load import pair_static_torque

DEFAULT_AMBIENT_TEMPERATURE = 25.0
"""degC, maxon's rating ambient."""


class Check(Enum):
    """One catalogue limit selection checks, named as a user reads it."""

    GEARHEAD_PEAK_TORQUE = "gearhead peak torque"
    GEARHEAD_RMS_TORQUE = "gearhead continuous torque"
    GEARHEAD_INPUT_SPEED = "gearhead input speed"
    MOTOR_SPEED = "motor speed"
    MOTOR_PEAK_TORQUE = "motor peak torque"
    MOTOR_POWER = "motor power"
    MOTOR_VOLTAGE = "motor voltage"
    WINDING_TEMPERATURE = "winding temperature"
    STATIC_LOAD = "static load"

    @property
    def unit(self) -> str:
        """Unit of the check's value and limit."""
        return _UNITS[self]


_UNITS = {
    Check.GEARHEAD_PEAK_TORQUE: "N·m",
    Check.GEARHEAD_RMS_TORQUE: "N·m",
    Check.GEARHEAD_INPUT_SPEED: "rad/s",
    Check.MOTOR_SPEED: "rad/s",
    Check.MOTOR_PEAK_TORQUE: "N·m",
    Check.MOTOR_POWER: "W",
    Check.MOTOR_VOLTAGE: "V",
    Check.WINDING_TEMPERATURE: "°C",
    Check.STATIC_LOAD: "N·m",
}


@dataclass(frozen=True, slots=True)
class CheckMargin:
    """One check of one pair: what is asked, the limit, and how far apart they are."""

    check: Check
    value: float
    """What the loads ask (N·m, rad/s, W or degC, `Check.unit`)."""
    limit: float
    """The catalogue limit in the same unit; NaN: not given, not checked."""
    reference: float = 0.0
    """Where the margin's scale starts: 0, or the ambient for the winding temperature."""

    @property
    def checked(self) -> bool:
        """Whether the catalogue gives the limit."""
        return math.isfinite(self.limit)

    @property
    def margin(self) -> float:
        """(limit - value) / (limit - reference): 0.25 = 25 % to spare, -0.1 = 10 % over."""
        if not self.checked:
            return math.nan
        span = self.limit - self.reference
        if not math.isfinite(self.value):
            return -math.inf
        return (self.limit - self.value) / span if span > 0.0 else -math.inf

    def exceeded(self, tolerance: float = 0.0) -> bool:
        """Whether the value is above the limit by more than `tolerance` (relative)."""
        return self.checked and self.margin < -tolerance

    @property
    def relaxation(self) -> float:
        """How much larger the limit (its span above the reference) must be to admit the value:
        0.12 = "allow 12 % more"; 0 when it already passes."""
        return max(0.0, -self.margin) if self.checked else 0.0

    def describe(self) -> str:
        """E.g. ``"motor speed 31 % (412 of 597 rad/s)"``."""
        if not self.checked:
            return f"{self.check.value} n/a (no catalogue limit)"
        return (
            f"{self.check.value} {self.margin:+.0%} ({self.value:.4g} of {self.limit:.4g} "
            f"{self.check.unit})"
        )


@dataclass(frozen=True, slots=True)
class PairMargins:
    """Every check of one motor + gearhead pair at one joint."""

    joint: int
    motor_part: str
    gearhead_part: str
    margins: tuple[CheckMargin, ...]
    temperature: WindingTemperature | None
    """The winding temperature of the repeated duty cycle; None without thermal data or
    without interval durations in the loads."""

    def margin(self, check: Check) -> CheckMargin | None:
        """The margin of one check, if it was made."""
        return next((m for m in self.margins if m.check is check), None)

    def failing(self, tolerance: float = 0.0) -> tuple[CheckMargin, ...]:
        """Checks whose limit is exceeded by more than `tolerance`.

        The tolerance forgives what a slower or gentler motion can avoid; the static load
        (`Check.STATIC_LOAD`) no motion avoids, so it has none, and a pair that fails it fails
        every limit it exceeds at all."""
        static = self.margin(Check.STATIC_LOAD)
        if static is not None and static.exceeded():
            tolerance = 0.0
        return tuple(m for m in self.margins if m.exceeded(tolerance))

    @property
    def smallest(self) -> CheckMargin | None:
        """The checked margin closest to (or furthest past) its limit."""
        checked = [m for m in self.margins if m.checked]
        return min(checked, key=lambda m: m.margin) if checked else None


def joint_temperature(
    loads: JointLoads, motor: MotorRecord, ratio: float, ambient: float
) -> WindingTemperature | None:
    """Winding temperature when the tasks' motor torques at `ratio` repeat as one duty cycle.

    Returns None when the motor lacks thermal figures or K_m, or the loads carry no durations.
    """
    network = ThermalNetwork.from_motor(motor)
    durations = loads.interval_durations
    if network is None or durations is None or not math.isfinite(motor.motor_constant):
        return None
    cycle = DutyCycle.from_torque(loads.joint_torque / ratio, durations, motor.motor_constant)
    return network_temperature(network, cycle, ambient)


def _volts_per_torque(motor: MotorRecord) -> float:
    """R / k_t, V/(N·m): turns the voltage limit |tau_m + K_m^2 w_m| <= tau_stall (N·m) into
    the terminal voltage against the voltage the stall torque implies (the nominal one)."""
    scale = motor.terminal_resistance / motor.torque_constant
    return scale if math.isfinite(scale) and scale > 0.0 else math.nan


def pair_margins(
    loads: JointLoads,
    motor: MotorRecord,
    gearhead: GearheadRecord,
    *,
    ambient: float = DEFAULT_AMBIENT_TEMPERATURE,
) -> PairMargins:
    """Every check of the pair against the joint loads (its exact `ratio` is used).

    Args:
        loads: What the trajectories ask of the joint.
        motor: Candidate motor.
        gearhead: Candidate gearhead.
        ambient: Ambient temperature for the thermal check, degC.
    """
    ratio = gearhead.ratio
    motor_torque = loads.joint_torque / ratio
    motor_speed = loads.joint_speed * ratio
    power = electrical_power(motor, motor_speed, motor_torque)
    back_emf = np.abs(back_emf_torque(motor, motor_speed, motor_torque))
    volts_per_torque = _volts_per_torque(motor)
    peak_speed = ratio * loads.peak_speed
    temperature = joint_temperature(loads, motor, ratio, ambient)
    margins = [
        CheckMargin(Check.GEARHEAD_PEAK_TORQUE, loads.peak_torque, gearhead.intermittent_torque),
        CheckMargin(Check.GEARHEAD_RMS_TORQUE, loads.rms_torque, gearhead.continuous_torque),
        CheckMargin(Check.GEARHEAD_INPUT_SPEED, peak_speed, gearhead.max_input_speed_intermittent),
        CheckMargin(Check.MOTOR_SPEED, peak_speed, motor.max_speed),
        CheckMargin(Check.MOTOR_PEAK_TORQUE, loads.peak_torque / ratio, peak_motor_torque(motor)),
        CheckMargin(
            Check.MOTOR_POWER, float(np.max(power, initial=-math.inf)), motor.nominal_power
        ),
        CheckMargin(
            Check.MOTOR_VOLTAGE,
            volts_per_torque * float(np.max(back_emf, initial=0.0)),
            volts_per_torque * motor.stall_torque,
        ),
        CheckMargin(
            Check.WINDING_TEMPERATURE,
            temperature.peak if temperature is not None else math.nan,
            temperature.limit if temperature is not None else math.nan,
            reference=ambient,
        ),
    ]
    if loads.static_torque > 0.0:  # measured (`codesign.selection.static_load`)
        static = pair_static_torque(motor, gearhead)[0]
        margins.append(CheckMargin(Check.STATIC_LOAD, loads.static_torque, static))
    return PairMargins(
        loads.joint, motor.part_number, gearhead.part_number, tuple(margins), temperature
    )
