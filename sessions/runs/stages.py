"""The pipeline's stage functions: each runs one stage on the run's state and says how it ended.

Every function takes the `RunState` (inputs, store, worker pool, and what earlier stages left)
and returns a `StageOutcome`; the pipeline times it, stores it and reports it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from codesign.errors import SelectionError, TooManyDesignsError
from codesign.model.ratings import DriveRatings
from codesign.ocp.results import SolveResult
from codesign.ocp.size import estimate_size
from codesign.selection.bom import bom_csv
from codesign.selection.candidates import SelectionResult
from codesign.selection.ranking import select_components
from codesign.selection.reoptimise import FixedDesign, optimise_fixed_designs
from codesign.simulation.closed_loop import simulate_results
from codesign.solvers.methods import codesign_method
from codesign.studies.compare import CASE_TITLES, Case, compare_cases
from codesign.studies.multistart import multistart_codesign
from sessions.engine_names import session_terms, session_text
from sessions.runs.inputs import selection_settings, too_many_designs_reason
from sessions.runs.report import (
    codesign_row,
    comparison_row,
    selection_row,
    simulation_row,
)
from sessions.runs.run_state import RunState
from sessions.runs.session_size import session_size
from sessions.runs.stage_outcomes import (
    TASKS_AT_TRIAL_DESIGN,
    Stage,
    StageOutcome,
    StagePhase,
    StageProgress,
    StageStatus,
)

BOM_CANDIDATES = 3
"""Ranks exported in the BOM: the winner and two runners-up."""


def codesign_stage(run: RunState) -> StageOutcome:
    """The multi-task co-design, from the session's initial design and any extra starts."""
    inputs = run.inputs
    _prepare_codesign(run)
    sink = run.iteration_sink(Stage.CODESIGN)
    settings = inputs.multistart
    if settings.screens(inputs.setup.transcription.points):
        message = (
            f"screening {settings.starts} starts at N_p = {settings.screen_points}, "
            "then refining the best"
        )
        run.emit(StageProgress(Stage.CODESIGN, 0, settings.starts + 1, message))
    multi = multistart_codesign(
        inputs.problem,
        settings,
        pool=run.spread,
        on_iteration=sink,
        on_screened=lambda done, total: run.emit(
            StageProgress(Stage.CODESIGN, done, total + 1, "starts screened")
        ),
        cancel=run.cancel,
        on_tasks=lambda done, total: run.emit(
            StageProgress(Stage.CODESIGN, done, total, TASKS_AT_TRIAL_DESIGN, within_iteration=True)
        ),
    )
    sink.flush()
    best = multi.best
    run.codesign = best
    run.multistart = multi.spread() if len(multi.results) > 1 else None
    summary = codesign_row(inputs, best, run.multistart)
    iterations = sum(r.iterations for r in multi.results)
    if multi.screen_points:
        iterations += best.iterations
    return StageOutcome(
        StageStatus.of_solve(best.status),
        iterations=iterations,
        summary=summary,
        arrays=codesign_arrays(best),
    )


def codesign_arrays(result: SolveResult) -> dict[str, np.ndarray]:
    """Trajectories of every task, stacked: keys q, v, a, tau_m, power, duration."""
    return {
        "q": np.stack([t.q for t in result.tasks]),
        "v": np.stack([t.v for t in result.tasks]),
        "a": np.stack([t.a for t in result.tasks]),
        "tau_m": np.stack([t.tau_m for t in result.tasks]),
        "power": np.stack([t.power for t in result.tasks]),
        "duration": np.array([t.duration for t in result.tasks]),
    }


def _prepare_codesign(run: RunState) -> None:
    """Build the co-design's solver before solving, saying what takes the time.

    Building a fatrop solver of a new problem size is one native call that cannot look at the
    cancel: the method says so (`interruptible=False`), so that the caller can end the process
    on a cancel instead of waiting.
    """
    inputs, stage = run.inputs, Stage.CODESIGN
    method = codesign_method(inputs.problem)
    estimate = estimate_size(session_size(inputs.spec, inputs.robot.nv)).wall_time

    def phase(description: str, interruptible: bool) -> None:
        run.emit(StagePhase(stage, description, interruptible=interruptible))
        run.emit(StageProgress(stage, 0, 1, description))

    method.prepare(inputs.problem, phase)
    solving = f"solving: {method.label}"
    run.emit(StagePhase(stage, solving, method.starts_interruptibly, estimate, method.solver_name))


def compare_stage(run: RunState) -> StageOutcome:
    """Table I: the cases of the comparison that were not skipped."""

    def progressed(case: Case | str, done: int, total: int) -> None:
        if isinstance(case, Case):
            units = ", tasks" if case in (Case.BASELINE_TO, Case.SINGLE_TASK) and total > 1 else ""
            message = f"{CASE_TITLES[case]}{units}"
        else:  # the held-out validation reports under its own name
            message = str(case)
        run.emit(StageProgress(Stage.COMPARE, done, total, message))

    sink = run.iteration_sink(Stage.COMPARE)
    comparison = compare_cases(
        run.inputs.problem,
        codesign_result=run.codesign,
        cases=run.cases,
        pool=run.spread,
        started=run.started_cases,
        on_iteration=sink,
        on_progress=progressed,
        cancel=run.cancel,
        held_out=run.inputs.held_out,
    )
    sink.flush()
    run.comparison = comparison
    complete = len(comparison.cases) == len(run.cases)
    return StageOutcome(
        StageStatus.FINISHED if complete else StageStatus.CANCELLED,
        iterations=sum(case.iterations for case in comparison.cases),
        summary=comparison_row(comparison, run.inputs.robot.joint_names),
    )


def select_stage(run: RunState) -> StageOutcome:
    """Rank the catalogue combinations around the co-design, each re-optimised."""
    if run.codesign is None or not run.codesign.converged:
        return StageOutcome.skipped("no converged co-design to select parts for")
    try:
        selection = _select(run, run.codesign)
    except TooManyDesignsError as error:  # refused before any solve: says nothing of feasibility
        reason = too_many_designs_reason(error, run.inputs.spec)
        return StageOutcome(StageStatus.NOT_RUN, summary={"reason": reason})
    except SelectionError as error:  # no candidates is an outcome of this stage, not a crash
        said = session_terms(error)
        reason = f"{said.message} ({said.hint})" if said.hint else said.message
        return StageOutcome(StageStatus.NO_FEASIBLE_DESIGN, summary={"reason": reason})
    run.selection = selection
    if selection.cancelled:
        status = StageStatus.CANCELLED
    elif selection.winner is None:
        status = StageStatus.NO_FEASIBLE_DESIGN
    else:
        status = StageStatus.FINISHED
    summary = selection_row(selection, run.inputs.robot.joint_names)
    if status is StageStatus.NO_FEASIBLE_DESIGN:  # the line the batch prints, and summary.json's
        summary["reason"] = no_design_reason(selection)
    return StageOutcome(
        status,
        iterations=sum(c.result.iterations for c in selection.candidates if c.result is not None),
        summary=summary,
    )


def no_design_reason(selection: SelectionResult) -> str:
    """One line for a selection that ranked no design: each joint left without a pair and what
    to relax (`Relaxation.describe`), else how the re-optimised designs ended."""
    if selection.relaxations:
        count = len(selection.relaxations)
        joints = "; ".join(session_text(r.describe()) for r in selection.relaxations)
        return f"{count} joint{'s' if count > 1 else ''} with no catalogue pair left: {joints}"
    statuses = sorted({c.status.value for c in selection.failed if c.status is not None})
    broken = sum(1 for c in selection.failed if c.limit_violations)
    return (
        f"none of the {selection.solved} designs re-optimised is usable (solver statuses: "
        f"{', '.join(statuses) or 'none'}; {broken} break a catalogue limit)"
    )


def _select(run: RunState, codesign: SolveResult) -> SelectionResult:
    def progressed(done: int, total: int) -> None:
        run.emit(StageProgress(Stage.SELECT, done, total, "designs re-optimised"))

    inputs = run.inputs
    return select_components(
        inputs.problem,
        codesign,
        inputs.catalogue,
        inputs.friction,
        settings=selection_settings(inputs.spec, workers=run.workers),
        pool=run.pool,
        on_progress=progressed,
        cancel=run.cancel,
    )


def simulate_stage(run: RunState) -> StageOutcome:
    """Predicted against simulated cost, as the paper's Fig. 11.

    Simulates the co-design, the selected parts' trajectories at the session's N_p, and the
    selected parts re-optimised on a finer grid (2 (N_p - 1) + 1 points). The winner at N_p (or
    the co-design, without a selection) is the stage's headline check.
    """
    sources = _simulation_sources(run)
    if not sources:
        return StageOutcome.skipped("no usable trajectories to simulate")
    inputs = run.inputs
    fine = "selected parts, fine"
    iterations = sum(result.iterations for label, result in sources if label.startswith(fine))
    if run.cancelled():
        return StageOutcome(StageStatus.CANCELLED, iterations, {"checks": []})
    reports = simulate_results(
        inputs.problem,
        [result for _, result in sources],
        settings=inputs.simulation,
        pool=run.pool,
        cancel=run.cancelled,
    )
    checks = []
    for (label, result), report in zip(sources, reports, strict=True):
        if report is None:
            return StageOutcome(StageStatus.CANCELLED, iterations, {"checks": checks})
        points = result.tasks[0].timepts.size
        checks.append({"simulated": label, **simulation_row(report, points=points)})
        run.simulations.append((label, report))
    headline = 1 if len(sources) > 1 else 0
    run.simulation = run.simulations[headline][1]
    summary = {**checks[headline], "checks": checks}
    return StageOutcome(StageStatus.FINISHED, iterations, summary)


def _simulation_sources(run: RunState) -> list[tuple[str, SolveResult]]:
    """(label, result) pairs to simulate, usable ones only."""
    points = run.inputs.setup.transcription.points
    sources = []
    if run.codesign is not None and run.codesign.status.usable:
        sources.append((f"co-design, N_p={points}", run.codesign))
    winner = run.selection.winner if run.selection is not None else None
    if winner is not None and winner.result is not None:
        sources.append((f"selected parts, N_p={points}", winner.result))
        ratings = tuple(DriveRatings.of_parts(p.motor, p.gearhead) for p in winner.parts)
        fine = _fine_reoptimisation(run, winner.result, 2 * (points - 1) + 1, ratings)
        if fine is not None and fine.status.usable:
            sources.append((f"selected parts, fine N_p={2 * (points - 1) + 1}", fine))
    return sources


def _fine_reoptimisation(
    run: RunState, result: SolveResult, points: int, ratings: tuple[DriveRatings, ...]
) -> SolveResult | None:
    """The selected parts re-optimised on a finer grid, with their ratings as constraints, one
    work unit per task."""
    inputs = run.inputs
    transcription = dataclasses.replace(inputs.setup.transcription, points=points)
    setup = dataclasses.replace(inputs.setup, transcription=transcription)
    parts = FixedDesign(tuple(result.actuators), warm_start=result, ratings=ratings)
    return optimise_fixed_designs(
        inputs.robot, inputs.tasks, [parts], setup=setup, pool=run.pool, cancel=run.cancel
    )[0]


def bom_stage(run: RunState) -> StageOutcome:
    """The bill of materials of the winner and the runners-up."""
    if run.selection is None or run.selection.winner is None:
        return StageOutcome.skipped("no selected parts")
    candidates = run.selection.candidates[:BOM_CANDIDATES]
    run.bom_csv = bom_csv(candidates, joint_names=run.inputs.robot.joint_names)
    if run.store is not None and run.run_id is not None:
        run.store.add_file(run.run_id, "bom.csv", run.bom_csv)
    return StageOutcome(StageStatus.FINISHED, summary={"ranks": [c.rank for c in candidates]})


STAGES: tuple[tuple[Stage, Callable[[RunState], StageOutcome]], ...] = (
    (Stage.CODESIGN, codesign_stage),
    (Stage.COMPARE, compare_stage),
    (Stage.SELECT, select_stage),
    (Stage.SIMULATE, simulate_stage),
    (Stage.BOM, bom_stage),
)
"""Every stage with its function, in run order."""
