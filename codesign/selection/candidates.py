"""What component selection hands back: catalogue designs, re-optimised and ranked."""

from __future__ import annotations

import math
from dataclasses import dataclass

from codesign.model.actuation import ActuatorParameters
from codesign.model.thermal import WindingTemperature
from codesign.ocp.results import SolveResult, SolveStatus
from codesign.selection.feasibility import ActiveConstraint, Rejection
from codesign.selection.margins import PairMargins
from codesign.selection.options import JointParts
from codesign.selection.relax import Relaxation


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
    """Catalogue limits the re-optimised trajectories exceed. The NLP imposes the gearhead
    ratings and the max motor speed, so for a converged solve only the winding temperature (not
    a constraint) can appear here; a candidate with any is not ranked."""
    margins: tuple[PairMargins, ...] = ()
    """Per joint, every check of the re-optimised trajectories against the parts' limits
    (with the winding temperature); empty without a result."""

    @property
    def temperatures(self) -> tuple[WindingTemperature | None, ...]:
        """Predicted winding temperature per joint (None: no thermal data or no result)."""
        return tuple(m.temperature for m in self.margins)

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
    """Solves that did not converge (see `Candidate.status`), or whose motion breaks a
    catalogue limit (see `Candidate.limit_violations`)."""
    rejections: tuple[Rejection, ...]
    """Parts dropped before any solve, with reasons."""
    options_per_joint: tuple[tuple[JointParts, ...], ...]
    """Pairs that passed the checks, per joint; the designs are their product."""
    wall_time: float
    """Whole selection, s."""
    cancelled: bool = False
    """The user stopped the selection; the lists hold what finished."""
    screened: tuple[PairMargins, ...] = ()
    """Every pair checked against the co-design's loads, passed or rejected, with its margins."""
    relaxations: tuple[Relaxation, ...] = ()
    """For each joint whose every pair was rejected: what to relax to admit one."""

    @property
    def winner(self) -> Candidate | None:
        """The best candidate, if any solve was usable."""
        return self.candidates[0] if self.candidates else None
