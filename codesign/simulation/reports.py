"""What a closed-loop simulation measures: each task's simulated energy, cost, tracking error
and saturation set against the optimiser's prediction (`TaskSimulation`), and a result's tasks
with the spread of those gaps (`SimulationReport`). Made by `codesign.simulation.closed_loop`."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from codesign.simulation.settings import SimulationSettings

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True, eq=False)
class TaskSimulation:
    """One task simulated in closed loop, against what the optimiser predicted for it.

    Traces hold K = ceil(round(T * rate) / record_every) samples: the state at the start of every
    `record_every`-th step and the motor torque applied over that step.
    """

    name: str
    duration: float
    """Simulated time, the task's final time T, s."""
    energy: float
    """Integral of sum_j max(P_j, 0) over the simulation, J."""
    predicted_energy: float
    """The optimiser's energy for the task, J."""
    cost: float
    """energy + w_t T + w_pos |p* - p(q(T))|^2 with the simulated q(T)."""
    predicted_cost: float
    position_error: float
    """Distance of the simulated payload from the target at T, m."""
    predicted_position_error: float
    """The optimiser's final payload distance from the target, m."""
    max_tracking_error: float
    """Largest |q_ref - q| over joints and steps, rad."""
    rms_tracking_error: float
    """Root mean square of q_ref - q over joints and steps, rad."""
    saturation_time: float
    """Time during which any joint's torque command was clipped, s."""
    feedback_share: float
    """RMS of the controller's correction (applied minus feed-forward motor torque) over the RMS
    of the feed-forward, all joints and steps: how much torque the optimised motion lacked."""
    timepts: FloatArray
    """Sample times, s, shape (K,)."""
    q: FloatArray
    """Joint positions, rad, shape (K, nv)."""
    q_ref: FloatArray
    """Reference joint positions, rad, shape (K, nv)."""
    v: FloatArray
    """Joint speeds, rad/s, shape (K, nv)."""
    tau_m: FloatArray
    """Applied (clipped) motor torques, N·m, shape (K, nv)."""
    motor_speed: FloatArray
    """Rotor speeds n v, rad/s, shape (K, nv)."""
    held_energy: float
    """The optimiser's torques held over each interval while the speed moves linearly, integrated
    exactly (`codesign.simulation.held_energy`), J: the predicted motion's energy in continuous
    time, which the simulation measures; `predicted_energy` prices each interval at its end
    speed instead."""

    @property
    def energy_rel_error(self) -> float:
        """|energy - predicted_energy| / predicted_energy."""
        return _relative_error(self.energy, self.predicted_energy)

    @property
    def held_energy_rel_error(self) -> float:
        """|energy - held_energy| / held_energy: the gap the simulation check flags."""
        return _relative_error(self.energy, self.held_energy)

    @property
    def cost_rel_error(self) -> float:
        """|cost - predicted_cost| / predicted_cost."""
        return _relative_error(self.cost, self.predicted_cost)


@dataclass(frozen=True, slots=True, eq=False)
class SimulationReport:
    """Every task of a result simulated, with the spread of simulated vs predicted numbers."""

    tasks: tuple[TaskSimulation, ...]
    energy_rel_error_median: float
    energy_rel_error_max: float
    cost_rel_error_median: float
    cost_rel_error_max: float
    wall_time: float
    """Whole simulation including worker start-up, s."""
    settings: SimulationSettings = field(default_factory=SimulationSettings)
    held_energy_rel_error_median: float = float("nan")
    """The tasks' median `TaskSimulation.held_energy_rel_error`."""
    held_energy_rel_error_max: float = float("nan")


def simulation_report(
    simulated: Sequence[TaskSimulation | None], settings: SimulationSettings, wall: float
) -> SimulationReport:
    """One result's report from its tasks' simulations (the dropped ones, None, left out)."""
    simulations = tuple(sim for sim in simulated if sim is not None)
    energy = [sim.energy_rel_error for sim in simulations]
    cost = [sim.cost_rel_error for sim in simulations]
    held = [sim.held_energy_rel_error for sim in simulations]
    return SimulationReport(
        tasks=simulations,
        energy_rel_error_median=float(np.median(energy)),
        energy_rel_error_max=float(np.max(energy)),
        cost_rel_error_median=float(np.median(cost)),
        cost_rel_error_max=float(np.max(cost)),
        wall_time=wall,
        settings=settings,
        held_energy_rel_error_median=float(np.median(held)),
        held_energy_rel_error_max=float(np.max(held)),
    )


def _relative_error(value: float, reference: float) -> float:
    """|value - reference| / |reference| (inf when the reference is 0 and value is not)."""
    gap = abs(value - reference)
    if reference == 0.0:
        return 0.0 if gap == 0.0 else float("inf")
    return gap / abs(reference)
