"""The output-side ratings of a catalogue drive that a fixed-design solve holds as constraints.

The actuation model's own limits (peak torque 3 tau_nom, power, voltage) are NLP rows for every
design; a continuous co-design adds the fitted gearhead strength (`catalogues.gearhead_torque`),
which a real part does not need. A real gearhead adds three more (maxon's ratings,
`catalogues.records.GearheadRecord`):
its max intermittent output torque at every node, its max continuous output torque as the RMS
joint torque of each task, and its max intermittent input speed, which joins the motor's own max
speed. `codesign.solvers.ipopt.builder` imposes them when a solve is given `DriveRatings`, so
component selection ranks only motions the parts can deliver.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from catalogues.records import GearheadRecord, MotorRecord


def _limit(value: float) -> float:
    """A catalogue limit, inf when the catalogue does not give it (NaN)."""
    return value if math.isfinite(value) and value > 0.0 else math.inf


@dataclass(frozen=True, slots=True)
class DriveRatings:
    """Ratings of one joint's drive (inf: no limit), SI units."""

    peak_output_torque: float
    """Max |joint torque| at any node, N m (gearhead max intermittent torque)."""
    continuous_output_torque: float
    """Max RMS joint torque over each task, N m (gearhead max continuous torque)."""
    max_motor_speed: float
    """Max |motor speed|, rad/s: the lower of the gearhead's max intermittent input speed and
    the motor's max speed."""

    @classmethod
    def of_parts(cls, motor: MotorRecord, gearhead: GearheadRecord) -> DriveRatings:
        """The ratings of a catalogue motor + gearhead pair."""
        return cls(
            peak_output_torque=_limit(gearhead.intermittent_torque),
            continuous_output_torque=_limit(gearhead.continuous_torque),
            max_motor_speed=min(
                _limit(gearhead.max_input_speed_intermittent), _limit(motor.max_speed)
            ),
        )
