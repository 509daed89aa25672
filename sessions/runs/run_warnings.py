"""Everything doubtful about a finished run, gathered once for `summary.json`, stderr and the app.

A solver status says whether the optimality conditions hold; it does not say whether every task
reached its target, whether the design sits at a bound or outside the catalogue data, or whether
the 10 kHz simulation agrees with the prediction task by task. `run_warnings` collects those
checks (`codesign.studies.flags`, `codesign.simulation.agreement`) from a `PipelineOutcome`.
"""

from __future__ import annotations

from dataclasses import dataclass

from codesign.ocp.results import SolveStatus
from codesign.simulation.agreement import Disagreement, disagreements
from codesign.studies.compare import CASE_TITLES, Case
from codesign.studies.flags import DesignFlag, TaskMiss, design_flags, task_misses
from sessions.engine_names import session_text
from sessions.runs.pipeline import PipelineOutcome


@dataclass(frozen=True, slots=True)
class RunWarnings:
    """The run's doubtful points, by where they come from; empty tuples when all is well."""

    not_optimum: str = ""
    """Why the co-design's design is not an optimum (cancelled, out of iterations), or ""."""
    design: tuple[DesignFlag, ...] = ()
    """The co-design's motor masses and ratios at a bound or outside the fitted data."""
    codesign_misses: tuple[TaskMiss, ...] = ()
    """Tasks the multi-task co-design left away from their target."""
    case_misses: tuple[tuple[Case, tuple[TaskMiss, ...]], ...] = ()
    """Per Table I case (those with a miss), its tasks away from the target."""
    unusable: tuple[tuple[Case, tuple[str, ...]], ...] = ()
    """Per Table I case marked (!), why: the solves that did not reach a usable point."""
    simulation: tuple[Disagreement, ...] = ()
    """Tasks of the headline simulation check out of tolerance, with the cause."""

    def lines(self) -> tuple[str, ...]:
        """One sentence per warning, for stderr and the app."""
        out = [self.not_optimum] if self.not_optimum else []
        out += [session_text(flag.message) for flag in self.design]
        out += [f"co-design: {miss.describe()}" for miss in self.codesign_misses]
        for case, misses in self.case_misses:
            if case is not Case.CODESIGN:  # the co-design's misses are listed above
                out += [f"{CASE_TITLES[case]}: {miss.describe()}" for miss in misses]
        for case, reasons in self.unusable:
            out += [f"{CASE_TITLES[case]} (!): {reason}" for reason in reasons]
        out += [f"simulation: {item.describe()}" for item in self.simulation]
        return tuple(out)

    def __bool__(self) -> bool:
        return bool(self.lines())


def not_optimum_warning(status: str, iterations: object, violation: object) -> str:
    """The warning that a co-design ended as `status` without converging, so that its design
    is only the point it reached ("" when it converged or was not run)."""
    if status in {"", SolveStatus.CONVERGED.value, SolveStatus.ACCEPTABLE.value}:
        return ""
    after = f" after {iterations} iterations" if isinstance(iterations, int) else ""
    worst = (
        f" (max constraint violation {violation:.1e})" if isinstance(violation, int | float) else ""
    )
    return (
        f"co-design {status.replace('_', ' ')}{after}: its design is the point it reached, "
        f"not an optimum{worst}; run it to the end before relying on it"
    )


def run_warnings(outcome: PipelineOutcome) -> RunWarnings:
    """The doubtful points of a run (see the module docstring)."""
    inputs, codesign = outcome.inputs, outcome.codesign
    design: tuple[DesignFlag, ...] = ()
    misses: tuple[TaskMiss, ...] = ()
    not_optimum = ""
    if codesign is not None:
        not_optimum = not_optimum_warning(
            codesign.status.value, codesign.iterations, codesign.max_constraint_violation
        )
        misses = task_misses(codesign.tasks)
        if codesign.design is not None:
            design = design_flags(
                codesign.design, inputs.bounds, inputs.actuation, inputs.robot.joint_names
            )
    case_misses, unusable = [], []
    for case in outcome.comparison.cases if outcome.comparison is not None else ():
        if case.misses:
            case_misses.append((case.case, case.misses))
        if case.unusable_solves:
            unusable.append((case.case, case.unusable_solves))
    simulated: tuple[Disagreement, ...] = ()
    if outcome.simulation is not None:
        simulated = disagreements(outcome.simulation, points=inputs.setup.transcription.points)
    return RunWarnings(not_optimum, design, misses, tuple(case_misses), tuple(unusable), simulated)
