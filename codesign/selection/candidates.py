"""What component selection hands back: catalogue designs, re-optimised and ranked."""

from __future__ import annotations

import math
from dataclasses import dataclass

from codesign.model.actuation import ActuatorParameters
from codesign.ocp.results import SolveResult, SolveStatus
from codesign.selection.feasibility import ActiveConstraint, Rejection
from codesign.selection.options import JointParts


@dataclass(frozen=True, slots=True, eq=False)
class Candidate:
    """One catalogue design, re-optimised over every task."""

    rank: int | None
    """1 = best total cost among usable solves; ``None`` for a solve that did not converge."""
    parts: tuple[JointParts, ...]
    """One entry per joint."""
    actuators: tuple[ActuatorParameters, ...]
    """Numeric actuator parameters of the parts, per joint."""
    result: SolveResult | None = None
    """The trajectory optimisation with these parts (``None`` only when built for export)."""
    active_constraints: tuple[ActiveConstraint, ...] = ()
    """Actuator limits the re-optimised trajectories ride on."""
    limit_violations: tuple[str, ...] = ()
    """Catalogue limits the NLP does not enforce (gearhead torque and input speed, motor max
    speed) that the re-optimised trajectories exceed."""

    @property
    def status(self) -> SolveStatus | None:
        """How the re-optimisation ended (``None`` without a result)."""
        return None if self.result is None else self.result.status

    @property
    def total_cost(self) -> float:
        """Weighted sum of task costs (NaN without a result)."""
        return math.nan if self.result is None else self.result.total_cost

    @property
    def mean_energy(self) -> float:
        """Mean task energy, J (NaN without a result)."""
        return math.nan if self.result is None else self.result.mean_energy

    @property
    def mean_duration(self) -> float:
        """Mean task duration, s (NaN without a result)."""
        return math.nan if self.result is None else self.result.mean_duration

    @property
    def total_mass(self) -> float:
        """Mass of every motor and gearhead, kg."""
        return sum(part.mass for part in self.parts)

    @property
    def part_numbers(self) -> tuple[tuple[str, str], ...]:
        """(motor, gearhead) part numbers per joint."""
        return tuple((p.motor.part_number, p.gearhead.part_number) for p in self.parts)


@dataclass(frozen=True, slots=True, eq=False)
class SelectionResult:
    """Ranked catalogue designs, the ones whose solve failed, and why other parts were dropped."""

    candidates: tuple[Candidate, ...]
    """Usable solves, best total cost first."""
    failed: tuple[Candidate, ...]
    """Solves that did not converge (see `Candidate.status`)."""
    rejections: tuple[Rejection, ...]
    """Parts dropped before any solve, with reasons."""
    options_per_joint: tuple[tuple[JointParts, ...], ...]
    """Pairs that passed the checks, per joint; the designs are their product."""
    wall_time: float
    """Whole selection, s."""
    cancelled: bool = False
    """The user stopped the selection; the lists hold what finished."""

    @property
    def winner(self) -> Candidate | None:
        """The best candidate, if any solve was usable."""
        return self.candidates[0] if self.candidates else None
