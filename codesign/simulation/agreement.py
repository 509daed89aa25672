"""Tasks whose 10 kHz simulated energy disagrees with the optimiser's prediction, and why.

A median over tasks hides a single task that costs three times its prediction, so every task is
checked on its own against `ENERGY_TOLERANCE`. The check sets the simulated energy against the
optimised motion's energy in continuous time (`TaskSimulation.held_energy`: the optimiser's
torques held over each interval while the speed moves linearly), not against the optimiser's
own figure, which prices each interval's power at its end speed and so overstates every
acceleration and every braking by ``h^2 n tau a / 2``: on arm6 (20 tasks, N_p 35) that alone put
the simulation of two tasks predicted at 0.92 J and 0.50 J 24 % and 26 % below the prediction,
and within 6 % and 10 % of their held energy (`codesign.simulation.held_energy`). Both figures
are reported. The likely cause of a gap that remains is named from what the simulation measured:

- the controller's torque was clipped by the motor limits (`saturation_time` > 0): the motion
  asks for more than the motors give, so the simulated robot does something else;
- otherwise the optimiser's grid is too coarse for the motion. The transcription is first-order
  (semi-implicit Euler, step h = T / (N_p - 1)): its torques are inverse dynamics at the grid's
  nodes held over each interval and the 10 kHz references pass between the nodes. The error
  shrinks with h; the controller's correction (`feedback_share`) is the visible part.

Measured on the UR5 of example-robot-data (3 tasks, seed 4, 0.1 kg payload, N_p = 12, the
steps about 0.19 s): the worst task simulated 33.7 J against 17.5 J predicted (+92 %), the
controller adding 13-37 % of the feed-forward torque. Fed the exact inverse dynamics of the
reference motion instead (`plant.reference_inverse_dynamics`), the controller adds 0.1 % and
the simulated energy is the same 33.6 J: the simulation is right about the motion, the
optimiser's coarse torques are 13-34 % (RMS) off it. At N_p = 35 the same tasks agree to 4.6 %
(median) and 15 % (worst). The remedy is more points, not a change to the simulation.
"""

from __future__ import annotations

from dataclasses import dataclass

from codesign.simulation.reports import SimulationReport, TaskSimulation

ENERGY_TOLERANCE = 0.2
"""Relative energy gap |simulated - held| / held above which a task is flagged (against the
prediction the bundled arm at N_p = 35 agrees to 2 % median and 4 % worst)."""

ENERGY_FLOOR = 0.1
"""J. Gaps smaller than this are never flagged: a task that barely moves has a tiny predicted
energy and a large relative gap that means nothing."""


@dataclass(frozen=True, slots=True)
class Disagreement:
    """One task whose simulated energy is out of tolerance, with both figures and the cause."""

    index: int
    name: str
    predicted_energy: float
    """J, the optimiser's."""
    simulated_energy: float
    """J, at the simulation rate."""
    relative_gap: float
    """(simulated - predicted) / predicted."""
    held_energy: float
    """J, the optimised motion in continuous time (`TaskSimulation.held_energy`)."""
    held_relative_gap: float
    """(simulated - held) / held: the gap that was out of tolerance."""
    cause: str
    """`saturation` or `coarse_grid`."""
    explanation: str

    def describe(self) -> str:
        """One line: both figures and the explanation."""
        return (
            f"{self.name}: simulated {self.simulated_energy:.3g} J against "
            f"{self.predicted_energy:.3g} J predicted ({self.relative_gap:+.0%}) and "
            f"{self.held_energy:.3g} J for the optimised motion in continuous time "
            f"({self.held_relative_gap:+.0%}); {self.explanation}"
        )


def disagreements(
    report: SimulationReport,
    *,
    points: int,
    tolerance: float = ENERGY_TOLERANCE,
) -> tuple[Disagreement, ...]:
    """The tasks of `report` whose simulated energy is out of tolerance against their held
    energy (the optimised motion in continuous time, module docstring).

    Args:
        report: The simulation check.
        points: N_p of the simulated solve (for the grid step in the explanation).
        tolerance: Relative gap above which a task is flagged.
    """
    found = []
    for index, task in enumerate(report.tasks):
        gap = task.energy - task.held_energy
        if abs(gap) <= ENERGY_FLOOR or task.held_energy_rel_error <= tolerance:
            continue
        cause, explanation = _cause(task, points)
        found.append(
            Disagreement(
                index=index,
                name=task.name,
                predicted_energy=task.predicted_energy,
                simulated_energy=task.energy,
                relative_gap=_signed_gap(task.energy, task.predicted_energy),
                held_energy=task.held_energy,
                held_relative_gap=_signed_gap(task.energy, task.held_energy),
                cause=cause,
                explanation=explanation,
            )
        )
    return tuple(found)


def _signed_gap(value: float, reference: float) -> float:
    return (value - reference) / reference if reference else float("inf")


def _cause(task: TaskSimulation, points: int) -> tuple[str, str]:
    if task.saturation_time > 0.0:
        return "saturation", (
            f"the motor limits clipped the controller for {1e3 * task.saturation_time:.0f} ms, "
            "so the simulated motion differs from the optimised one"
        )
    step = task.duration / max(points - 1, 1)
    return "coarse_grid", (
        f"the optimiser's grid is coarse for this motion (N_p = {points}, step {step:.3g} s; "
        f"the controller added {task.feedback_share:.0%} of the feed-forward torque): "
        "the first-order transcription's error shrinks with the step, use more points"
    )
