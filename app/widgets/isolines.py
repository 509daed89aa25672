"""Sampled curves of constant electrical power in the motor torque-speed plane (for plotting).

Electrical power is P = w tau + tau^2 / K_m^2 (`codesign.model.actuation.electrical_power`); along a
curve of constant P0 the speed is w = (P0 - tau^2 / K_m^2) / tau.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

ISOLINE_LEVELS = (-50.0, -25.0, -10.0, 0.0, 10.0, 25.0, 50.0, 75.0, 100.0)
"""Power levels drawn, W (the paper's Fig. 7)."""


def isoline(
    motor_constant: float,
    power: float,
    torque_range: tuple[float, float],
    speed_range: tuple[float, float],
    samples: int = 200,
) -> list[tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]:
    """Pieces of the curve P = `power` inside the plotted window.

    Args:
        motor_constant: K_m, N m/sqrt(W).
        power: The level P0, W.
        torque_range: Motor torque window (min, max), N m.
        speed_range: Motor speed window (min, max), rad/s.
        samples: Torque samples across the window.

    Returns:
        (torque, speed) arrays per continuous piece (the curve is split at tau = 0).
    """
    low, high = torque_range
    torques = np.linspace(low, high, samples)
    pieces = []
    for side in (torques[torques < 0.0], torques[torques > 0.0]):
        if side.size == 0:
            continue
        speeds = (power - side**2 / motor_constant**2) / side
        inside = (speeds >= speed_range[0]) & (speeds <= speed_range[1])
        if np.count_nonzero(inside) >= 2:
            pieces.append((side[inside], speeds[inside]))
    return pieces
