"""Predicted winding temperature of the co-design's continuous motors.

The fitted actuation model has no thermal figures, so each joint borrows the thermal network of
the catalogue motor nearest in mass (among the motors the model was fitted on that have all
five thermal figures; ties go to the higher power rating). The copper loss is the co-design's
own: its motor torque with the fitted K_m of that joint's mass. Nearest-in-mass rather than a
regression, because thermal resistance and time constants follow a motor's construction
(ventilated, open rotor, flat) as much as its mass, and a regression over the handful of EC flat
windings would hide that.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from catalogues.records import MotorRecord
from codesign.model.thermal import DutyCycle, ThermalNetwork, WindingTemperature
from codesign.model.thermal import winding_temperature as network_temperature
from codesign.ocp.results import SolveResult


@dataclass(frozen=True, slots=True)
class FittedTemperature:
    """One joint of the continuous design: its predicted temperature and where the network
    came from."""

    joint: int
    motor_mass: float
    """The co-design's motor mass, kg."""
    temperature: WindingTemperature
    reference: MotorRecord
    """The catalogue motor whose thermal figures were borrowed."""


def nearest_thermal_motor(motors: Sequence[MotorRecord], mass: float) -> MotorRecord | None:
    """The motor with thermal figures nearest to `mass` kg (ties: higher power rating)."""
    usable = [m for m in motors if ThermalNetwork.from_motor(m) is not None]
    if not usable:
        return None
    return min(usable, key=lambda m: (abs(m.mass - mass), -m.nominal_power, m.part_number))


def codesign_temperatures(
    result: SolveResult, motors: Sequence[MotorRecord], ambient: float
) -> tuple[FittedTemperature, ...]:
    """Winding temperature per joint of a co-design's motion, tasks repeated as a duty cycle.

    Args:
        result: A co-design (it must carry its design and numeric actuators).
        motors: The catalogue motors the actuation model was fitted on.
        ambient: degC.

    Returns:
        One entry per joint that has a reference motor (empty without a design).
    """
    if result.design is None or not result.tasks:
        return ()
    durations = np.concatenate([np.diff(t.timepts) for t in result.tasks])
    found = []
    for j, (mass, actuator) in enumerate(
        zip(result.design.motor_mass, result.actuators, strict=True)
    ):
        reference = nearest_thermal_motor(motors, float(mass))
        motor_constant = float(actuator.motor_constant)
        if reference is None or not (math.isfinite(motor_constant) and motor_constant > 0.0):
            continue
        network = ThermalNetwork.from_motor(reference)
        assert network is not None
        torque = np.concatenate([t.tau_m[:, j] for t in result.tasks])
        cycle = DutyCycle.from_torque(torque, durations, motor_constant)
        temperature = network_temperature(network, cycle, ambient)
        found.append(FittedTemperature(j, float(mass), temperature, reference))
    return tuple(found)
