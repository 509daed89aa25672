"""What component selection hands back: catalogue designs, re-optimised and ranked."""

from __future__ import annotations

import math
from dataclasses import dataclass

from codesign.model.actuation import ActuatorParameters
from codesign.model.thermal import WindingTemperature
from codesign.ocp.results import SolveResult, SolveStatus
from codesign.selection.estimate import MotionCost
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
    estimate: MotionCost | None = None
    """The co-design's motion costed with these parts (`codesign.selection.estimate`): the
    motion before the parts' ratings were imposed."""
    reoptimised_under_ratings: tuple[str, ...] = ()
    """Why its parts were re-optimised under their ratings: each limit a part exceeds on the
    co-design's own motion (within `SelectionSettings.limit_tolerance`), which the
    re-optimisation held as a constraint; empty when the co-design's motion fits every part."""

    @property
    def cost_of_ratings(self) -> tuple[float, float]:
        """(energy in J, duration in s) the re-optimised motion differs from the co-design's
        motion run on these parts (`estimate`), task means; NaN without a result or estimate.
        For a design re-optimised under its ratings it is what fitting them cost (with what
        re-optimising for the parts gains)."""
        if self.result is None or self.estimate is None:
            return (math.nan, math.nan)
        return (
            self.mean_energy - self.estimate.mean_energy,
            self.mean_duration - self.estimate.mean_duration,
        )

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


@dataclass(frozen=True, slots=True)
class RatedPair:
    """A pair over a limit on the co-design's motion, re-optimised under its ratings."""

    joint: int
    motor_part: str
    gearhead_part: str
    reasons: tuple[str, ...]
    """Each limit the co-design's motion exceeds, one sentence naming the joint and numbers."""
    best_rank: int | None
    """Rank of the best ranked design holding the pair; None: none was ranked (not solved,
    or its solves failed)."""
    energy_change: float
    """Mean task energy of that design re-optimised minus the co-design's motion on its
    parts, J (`Candidate.cost_of_ratings`); NaN when `best_rank` is None."""
    duration_change: float
    """The same for the mean task duration, s."""

    def describe(self) -> str:
        """E.g. ``"shoulder_pitch: 597974 + 223085 re-optimised under its ratings (rank 2:
        +0.31 J, +0.04 s per task): ..."``."""
        if self.best_rank is None:
            cost = "no design holding it was ranked"
        else:
            cost = (
                f"rank {self.best_rank}: {self.energy_change:+.3g} J, "
                f"{self.duration_change:+.3g} s per task"
            )
        return (
            f"{self.motor_part} + {self.gearhead_part} re-optimised under its ratings ({cost}): "
            + "; ".join(self.reasons)
        )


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
    reoptimised_under_ratings: tuple[RatedPair, ...] = ()
    """Pairs over a limit on the co-design's motion by at most the margin
    (`SelectionSettings.limit_tolerance`): kept, re-optimised with their ratings as
    constraints, each with what that cost in its best ranked design."""
    estimated: int = 0
    """Designs ranked by estimate (every combination of the options per joint)."""
    search_stop: str = ""
    """Why the best-first re-optimisation stopped (`codesign.selection.search`)."""

    @property
    def solved(self) -> int:
        """Designs re-optimised."""
        return len(self.candidates) + len(self.failed)

    @property
    def winner(self) -> Candidate | None:
        """The best candidate, if any solve was usable."""
        return self.candidates[0] if self.candidates else None
