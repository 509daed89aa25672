"""What the torque-speed plots of the results view can show: one source per solved design (the
co-design, the baseline cases, the selected parts), with its actuators and trajectories."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from codesign.model.actuation import ActuatorParameters
from codesign.ocp.results import SolveResult
from codesign.studies.compare import Case
from sessions.runs.pipeline import PipelineOutcome


@dataclass(frozen=True, slots=True)
class PlotSource:
    """One solve to plot, with the actuators whose envelope and isolines go under it."""

    result: SolveResult
    actuators: tuple[ActuatorParameters, ...]

    @property
    def motor_constants(self) -> tuple[float, ...]:
        """K_m per joint, N·m/sqrt(W)."""
        return tuple(float(actuator.motor_constant) for actuator in self.actuators)


def _source(
    result: SolveResult | None, actuators: Sequence[ActuatorParameters] = ()
) -> PlotSource | None:
    """A source for `result` (None: nothing to plot); isolines from `actuators` if given."""
    if not isinstance(result, SolveResult) or not result.tasks:
        return None
    return PlotSource(result, tuple(actuators or result.actuators))


def trajectory_sources(outcome: PipelineOutcome) -> dict[str, PlotSource]:
    """The solves with trajectories, by label in display order: baseline, baseline + TO,
    co-design, and the selected parts (the winner of the ranking)."""
    found: dict[str, PlotSource | None] = {}
    comparison = outcome.comparison
    for label, case in (("baseline", Case.BASELINE), ("baseline + TO", Case.BASELINE_TO)):
        result = comparison.case(case) if comparison is not None else None
        found[label] = _source(result.solves[0]) if result is not None and result.solves else None
    codesign = outcome.codesign
    if codesign is None and comparison is not None:
        case_result = comparison.case(Case.CODESIGN)
        codesign = case_result.solves[0] if case_result and case_result.solves else None
    found["co-design"] = _source(codesign)
    candidates = outcome.selection.candidates if outcome.selection is not None else ()
    winner = next((c for c in candidates if c.rank == 1), candidates[0] if candidates else None)
    if winner is not None:
        found["selected parts"] = _source(winner.result, winner.actuators)
    return {label: source for label, source in found.items() if source is not None}
