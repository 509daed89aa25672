"""The optimised motion's energy in continuous time: what the simulation check compares with.

The transcription prices interval k's electrical power at its end speed: ``h sum_j max(P_kj, 0)``
with ``P = n v_k+1 tau_m,k + tau_m,k^2 / K_m^2`` (`codesign.ocp.evaluation`). Over the interval
the motor torque is held (the zero-order hold the simulation feeds forward) while the speed moves
linearly from v_k to v_k+1 (``v_k+1 = v_k + h a_k``), so the power is linear in time and
``max(P, 0)`` integrates exactly. The end-speed price overstates the mechanical part by
``h^2 n tau_m,k a_k / 2`` per interval, and ``tau_m a`` is positive whenever a joint speeds up
(tau and a alike) or brakes (both negative): the prediction is biased high by an amount that
does not depend on the task's energy.

Measured on arm6 (issue 24: the arm3 paper session's settings, 20 tasks at N_p 35, seed 7,
`bench/bench_simulation_gap.py`): tasks 4 and 12 were predicted 0.924 J and 0.501 J and
simulated 0.703 J and 0.373 J (-24.0 %, -25.6 %); priced this way the same torques cost
0.662 J and 0.338 J, and the simulation is within 6.2 % and 10.4 % of that. The copper loss is
the same both ways (1.74 J on task 4); the net mechanical work is -8.71 J priced at the end
speeds and -10.08 J held (simulated -10.00 J), the discarded braking power 7.90 J and 9.01 J
(simulated 8.94 J): the gap is the end-speed price of the mechanical power, about 0.2 J, which
weighs on downhill tasks whose energy is a small remainder. Over the 20 tasks the worst gap fell
from 25.6 % to 10.4 % and the median rose from 2.6 % to 5.6 %: the two errors had partly
cancelled. What remains is the controller's correction of the grid's torques (the simulation is
above the held energy on 19 of the 20 tasks), which shrinks with the step.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from codesign.model.actuation import ActuatorParameters
from codesign.ocp.results import TaskTrajectory

FloatArray = npt.NDArray[np.float64]

__all__ = ["held_torque_energy", "positive_linear_integral"]


def positive_linear_integral(start: FloatArray, end: FloatArray, length: float) -> FloatArray:
    """Integral of max(p(t), 0) over [0, length] for p linear from `start` to `end`, elementwise."""
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    both = 0.5 * length * (start + end)
    positive = np.maximum(start, end)
    span = np.abs(end - start)
    crossing = 0.5 * length * positive**2 / np.where(span > 0.0, span, 1.0)
    return np.where(
        (start >= 0.0) & (end >= 0.0), both, np.where((start <= 0.0) & (end <= 0.0), 0.0, crossing)
    )


def held_torque_energy(drive: ActuatorParameters, trajectory: TaskTrajectory) -> float:
    """``int sum_j max(P_j, 0) dt`` of `trajectory`'s held torques over its linear speeds, J.

    `drive` holds every joint's parameters stacked into arrays of shape (nv,)
    (`codesign.model.actuation.stacked_actuators`). The speeds are those the simulation's
    references pass through, ``v_0 + h cumsum(a)`` (the trajectory's node speeds to the
    solver's tolerance).
    """
    a, tau = trajectory.a, trajectory.tau_m
    h = trajectory.duration / a.shape[0]
    v = np.vstack([trajectory.v[0], trajectory.v[0] + h * np.cumsum(a, axis=0)])
    copper = tau**2 / drive.motor_constant**2
    start = drive.gear_ratio * v[:-1] * tau + copper
    end = drive.gear_ratio * v[1:] * tau + copper
    return float(np.sum(positive_linear_integral(start, end, h)))
