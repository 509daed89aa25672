"""The motor's torque-speed envelope of one actuator, sampled for plotting: the voltage limit
``|tau_m + K_m^2 w_m| <= tau_stall`` (two parallel lines), the no-load speed where they meet zero
torque, the peak (3 tau_nom) and nominal torque, and the P_nom power limit.

The limits come from `codesign.model.actuation`, the formulas the NLP constrains with.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from codesign.model.actuation import ActuatorParameters, no_load_speed, peak_motor_torque

Piece = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]
"""(motor torque in N·m, motor speed in rad/s) samples of one continuous curve."""


@dataclass(frozen=True, slots=True)
class Envelope:
    """The limits of one actuator in the motor torque-speed plane (SI units)."""

    motor_constant: float
    """K_m, N·m/sqrt(W)."""
    nominal_torque: float
    peak_torque: float
    stall_torque: float
    no_load_speed: float
    """rad/s."""
    nominal_power: float
    """W."""

    @classmethod
    def of(cls, actuator: ActuatorParameters) -> Envelope:
        """The envelope of a numeric actuator (a solve's or a catalogue pair's)."""
        return cls(
            motor_constant=float(actuator.motor_constant),
            nominal_torque=float(actuator.nominal_torque),
            peak_torque=float(peak_motor_torque(actuator)),
            stall_torque=float(actuator.stall_torque),
            no_load_speed=float(no_load_speed(actuator)),
            nominal_power=float(actuator.nominal_power),
        )

    def voltage_lines(
        self,
        torque_range: tuple[float, float],
        speed_range: tuple[float, float],
        samples: int = 200,
    ) -> list[Piece]:
        """The two lines ``tau + K_m^2 w = +-tau_stall`` inside the window (each may be absent)."""
        torques = np.linspace(*torque_range, samples)
        pieces = []
        for sign in (1.0, -1.0):
            speeds = (sign * self.stall_torque - torques) / self.motor_constant**2
            inside = (speeds >= speed_range[0]) & (speeds <= speed_range[1])
            if np.count_nonzero(inside) >= 2:
                pieces.append((torques[inside], speeds[inside]))
        return pieces

    def window(self, torque: npt.NDArray[np.float64], speed: npt.NDArray[np.float64]):
        """Axis ranges that hold the data, the peak torque and the no-load speed (10 % margin)."""
        return (
            _padded(np.concatenate([torque, [-self.peak_torque, self.peak_torque]])),
            _padded(np.concatenate([speed, [-self.no_load_speed, self.no_load_speed]])),
        )


def _padded(values: npt.NDArray[np.float64]) -> tuple[float, float]:
    low, high = float(np.min(values)), float(np.max(values))
    span = max(high - low, 1e-6)
    return low - 0.1 * span, high + 0.1 * span


def data_window(values: npt.NDArray[np.float64]) -> tuple[float, float]:
    """The range of `values` with a 10 % margin (the zoomed view: the data alone)."""
    return _padded(values)
