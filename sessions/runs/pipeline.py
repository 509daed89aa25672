"""The whole designer run, stage by stage: co-design, comparison, selection, simulation, BOM.

Both front ends call `run_pipeline`; it reports progress through events (never touching a UI)
and, given a result store, commits each finished stage in its own transaction so an interrupted
run keeps everything that finished before it.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from enum import StrEnum

from codesign.errors import SelectionError
from codesign.ocp.results import IterationReport, SolveResult, SolveStatus
from codesign.parallel import run_units
from codesign.selection.bom import bom_csv
from codesign.selection.ranking import SelectionResult, SelectionSettings, select_components
from codesign.simulation.closed_loop import SimulationReport, simulate_result
from codesign.solvers.fatrop.builder import StageCodesign
from codesign.solvers.native import fallback_notices
from codesign.solvers.solve import optimise_trajectories
from codesign.studies.compare import Case, CaseComparison, compare_cases
from codesign.studies.multistart import best_of, codesign_from, start_designs
from sessions.runs.inputs import (
    ProblemInputs,
    problem_inputs,
    selection_settings,
    session_codesign,
)
from sessions.runs.stage_records import (
    codesign_arrays,
    codesign_summary,
    comparison_summary,
    multistart_rows,
    selection_summary,
    simulation_summary,
)
from sessions.spec import SessionSpec
from sessions.store import ResultStore, software_versions
from sessions.store_records import IterationBuffer, RunStatus
from sessions.toml_io import dump_session

BOM_CANDIDATES = 3
"""Ranks exported in the BOM: the winner and two runners-up."""


class Stage(StrEnum):
    """The pipeline's stages, in the order they run."""

    CODESIGN = "codesign"
    COMPARE = "compare"
    SELECT = "select"
    SIMULATE = "simulate"
    BOM = "bom"


@dataclass(frozen=True, slots=True)
class StageStarted:
    """A stage began."""

    stage: Stage


@dataclass(frozen=True, slots=True)
class StageIteration:
    """One IPOPT iteration inside a stage."""

    stage: Stage
    report: IterationReport


@dataclass(frozen=True, slots=True)
class StageProgress:
    """Progress over a stage's independent units (cases, candidates, tasks)."""

    stage: Stage
    done: int
    total: int
    message: str = ""


@dataclass(frozen=True, slots=True)
class StageFinished:
    """A stage ended (or was skipped because an earlier one failed)."""

    stage: Stage
    status: str
    wall_time: float


PipelineEvent = StageStarted | StageIteration | StageProgress | StageFinished
EventCallback = Callable[[PipelineEvent], None]


@dataclass(frozen=True, slots=True, eq=False)
class PipelineOutcome:
    """What a run produced; stages that did not run are None."""

    status: RunStatus
    run_id: int | None
    inputs: ProblemInputs
    codesign: SolveResult | None = None
    comparison: CaseComparison | None = None
    simulation: SimulationReport | None = None
    selection: SelectionResult | None = None
    bom_csv: str | None = None
    """The BOM of the winner and runners-up (`BOM_CANDIDATES` ranks), as CSV text."""
    simulations: tuple[tuple[str, SimulationReport], ...] = ()
    """Every simulation check (co-design, selected parts, finer grid), labelled."""
    stage_status: tuple[tuple[Stage, str, float], ...] = field(default_factory=tuple)
    """(stage, status, wall time in s) for every stage that ran."""


@dataclass(slots=True)
class _Run:
    """Mutable bookkeeping of one run (kept inside this module)."""

    inputs: ProblemInputs
    store: ResultStore | None
    run_id: int | None
    on_event: EventCallback | None
    cancel: Callable[[], bool] | None
    stages: list[tuple[Stage, str, float]] = field(default_factory=list)
    codesign: SolveResult | None = None
    comparison: CaseComparison | None = None
    simulation: SimulationReport | None = None
    selection: SelectionResult | None = None
    bom_csv: str | None = None
    cases: tuple[Case, ...] = tuple(Case)
    simulations: list[tuple[str, SimulationReport]] = field(default_factory=list)

    def emit(self, event: PipelineEvent) -> None:
        if self.on_event is not None:
            self.on_event(event)

    def cancelled(self) -> bool:
        return self.cancel is not None and self.cancel()

    def iteration_sink(self, stage: Stage) -> _IterationSink:
        buffer = (
            self.store.iteration_buffer(self.run_id, stage.value)
            if self.store is not None and self.run_id is not None
            else None
        )
        return _IterationSink(stage, buffer, self.emit)


@dataclass(slots=True)
class _IterationSink:
    """Stores each IPOPT iteration in batches and forwards it as an event."""

    stage: Stage
    buffer: IterationBuffer | None
    emit: EventCallback

    def __call__(self, report: IterationReport) -> None:
        if self.buffer is not None:
            self.buffer(report)
        self.emit(StageIteration(self.stage, report))

    def flush(self) -> None:
        if self.buffer is not None:
            self.buffer.flush()


def run_pipeline(
    spec: SessionSpec,
    *,
    store: ResultStore | None = None,
    skip: Collection[Stage | Case] = (),
    on_event: EventCallback | None = None,
    cancel: Callable[[], bool] | None = None,
    workers: int | None = None,
    cluster: str | None = None,
) -> PipelineOutcome:
    """Run every stage not in `skip`; bad input raises CodesignError before any solve.

    `skip` may also name comparison cases (e.g. `Case.SINGLE_TASK`, the slowest: one
    co-design per task), which the compare stage then leaves out.
    """
    inputs = problem_inputs(spec)
    run_id = (
        store.start_run(dump_session(spec), spec.name, software_versions())
        if store is not None
        else None
    )
    run = _Run(inputs, store, run_id, on_event, cancel)
    run.cases = tuple(case for case in Case if case not in skip)
    status = RunStatus.FINISHED
    try:
        for stage, action in _STAGES:
            if stage in skip:
                continue
            if run.cancelled():
                status = RunStatus.CANCELLED
                break
            if not _run_stage(run, stage, action, workers, cluster):
                status = RunStatus.CANCELLED if run.cancelled() else RunStatus.FAILED
                break
        if status is RunStatus.FINISHED and run.cancelled():
            status = RunStatus.CANCELLED
    except KeyboardInterrupt:
        status = RunStatus.CANCELLED
        raise
    except BaseException:
        status = RunStatus.FAILED
        raise
    finally:
        if store is not None and run_id is not None:
            store.finish_run(run_id, status)
    return PipelineOutcome(
        status=status,
        run_id=run_id,
        inputs=inputs,
        codesign=run.codesign,
        comparison=run.comparison,
        simulation=run.simulation,
        selection=run.selection,
        bom_csv=run.bom_csv,
        simulations=tuple(run.simulations),
        stage_status=tuple(run.stages),
    )


def _run_stage(
    run: _Run,
    stage: Stage,
    action: Callable[[_Run, int | None, str | None], tuple[str, int, dict, dict]],
    workers: int | None,
    cluster: str | None,
) -> bool:
    """Run one stage and commit it; False when the run cannot go on."""
    run.emit(StageStarted(stage))
    started = time.perf_counter()
    with fallback_notices(lambda message: run.emit(StageProgress(stage, 0, 1, message))):
        status, iterations, summary, arrays = action(run, workers, cluster)
    wall = time.perf_counter() - started
    if run.store is not None and run.run_id is not None:
        run.store.finish_stage(run.run_id, stage.value, status, wall, iterations, summary, arrays)
    run.stages.append((stage, status, wall))
    run.emit(StageFinished(stage, status, wall))
    # "skipped" (nothing to do, e.g. no co-design to simulate) lets later stages run.
    return status not in {SolveStatus.CANCELLED.value, SolveStatus.FAILED.value} and not (
        run.cancelled()
    )


def _codesign_stage(run: _Run, workers: int | None, cluster: str | None) -> tuple:
    inputs = run.inputs
    if inputs.setup.solver.codesign_solver == "fatrop":
        chain = StageCodesign(
            inputs.robot, tuple(inputs.tasks), inputs.setup, inputs.actuation, inputs.bounds
        )
        if chain.needs_compiling():
            message = "compiling the stage functions to C (once per robot and machine)"
            run.emit(StageProgress(Stage.CODESIGN, 0, 1, message))
    sink = run.iteration_sink(Stage.CODESIGN)
    result = session_codesign(inputs, on_iteration=sink, cancel=run.cancel)
    sink.flush()
    starts = start_designs(inputs.initial_design, inputs.bounds, inputs.spec.solver.multistart)
    results = [result]
    if len(starts) > 1 and not run.cancelled():
        extra = run_units(
            codesign_from,
            [(inputs.problem, tuple(d.vector)) for d in starts[1:]],
            workers=workers,
            cluster=cluster,
            cancel=run.cancel,
        )
        results += [r for r in extra if r is not None]
    best = best_of(results)
    run.codesign = results[best]
    summary = codesign_summary(inputs, results[best])
    if len(results) > 1:
        summary["multistart"] = multistart_rows(inputs, starts, results, best)
    iterations = sum(r.iterations for r in results)
    return results[best].status.value, iterations, summary, codesign_arrays(results[best])


def _compare_stage(run: _Run, workers: int | None, cluster: str | None) -> tuple:
    def progressed(case: Case, done: int, total: int) -> None:
        run.emit(StageProgress(Stage.COMPARE, done, total, case.value))

    sink = run.iteration_sink(Stage.COMPARE)
    comparison = compare_cases(
        run.inputs.problem,
        codesign_result=run.codesign,
        cases=run.cases,
        workers=workers,
        cluster=cluster,
        on_iteration=sink,
        on_progress=progressed,
        cancel=run.cancel,
    )
    sink.flush()
    run.comparison = comparison
    complete = len(comparison.cases) == len(run.cases)
    status = "finished" if complete else SolveStatus.CANCELLED.value
    iterations = sum(case.iterations for case in comparison.cases)
    return status, iterations, comparison_summary(comparison), {}


def _select_stage(run: _Run, workers: int | None, cluster: str | None) -> tuple:
    """Rank the catalogue combinations around the co-design, each re-optimised."""
    if run.codesign is None or not run.codesign.converged:
        return "skipped", 0, {"reason": "no converged co-design to select parts for"}, {}
    inputs, spec = run.inputs, run.inputs.spec

    def progressed(done: int, total: int) -> None:
        run.emit(StageProgress(Stage.SELECT, done, total, "designs re-optimised"))

    settings = selection_settings(spec, workers=workers)
    try:
        selection = _select(run, settings, progressed)
    except SelectionError as error:  # no candidates is an outcome of this stage, not a crash
        reason = f"{error.message} ({error.hint})" if error.hint else error.message
        return "no_feasible_design", 0, {"reason": reason}, {}
    run.selection = selection
    if selection.cancelled:
        status = SolveStatus.CANCELLED.value
    else:
        status = "finished" if selection.winner is not None else "no_feasible_design"
    iterations = sum(c.result.iterations for c in selection.candidates if c.result is not None)
    return status, iterations, selection_summary(selection, inputs.robot.joint_names), {}


def _select(
    run: _Run, settings: SelectionSettings, progressed: Callable[[int, int], None]
) -> SelectionResult:
    inputs = run.inputs
    assert run.codesign is not None
    return select_components(
        inputs.robot,
        inputs.tasks,
        run.codesign,
        inputs.catalogue,
        inputs.friction,
        setup=inputs.setup,
        settings=settings,
        on_progress=progressed,
        cancel=run.cancel,
    )


def _simulate_stage(run: _Run, workers: int | None, cluster: str | None) -> tuple:
    """Predicted against simulated cost, as the paper's Fig. 11.

    Simulates the co-design, the selected parts' trajectories at the session's N_p, and the
    selected parts re-optimised on a finer grid (2 (N_p - 1) + 1 points). The winner at N_p (or
    the co-design, without a selection) is the stage's headline check.
    """
    sources = _simulation_sources(run)
    if not sources:
        return "skipped", 0, {"reason": "no usable trajectories to simulate"}, {}
    inputs, checks, iterations = run.inputs, [], 0
    for label, result in sources:
        if run.cancelled():
            return SolveStatus.CANCELLED.value, iterations, {"checks": checks}, {}
        iterations += result.iterations if label.startswith("selected parts, fine") else 0
        report = simulate_result(
            inputs.robot,
            result,
            inputs.tasks,
            payload_mass=inputs.setup.payload_mass,
            weights=inputs.setup.weights,
            settings=inputs.simulation,
            friction_smoothing=inputs.setup.transcription.friction_smoothing,
            workers=workers,
        )
        checks.append({"simulated": label, **simulation_summary(report)})
        run.simulations.append((label, report))
    headline = 1 if len(sources) > 1 else 0
    run.simulation = run.simulations[headline][1]
    summary = {**checks[headline], "checks": checks}
    return "finished", iterations, summary, {}


def _simulation_sources(run: _Run) -> list[tuple[str, SolveResult]]:
    """(label, result) pairs to simulate, usable ones only."""
    points = run.inputs.setup.transcription.points
    sources = []
    if run.codesign is not None and run.codesign.status.usable:
        sources.append((f"co-design, N_p={points}", run.codesign))
    winner = run.selection.winner if run.selection is not None else None
    if winner is not None and winner.result is not None:
        sources.append((f"selected parts, N_p={points}", winner.result))
        fine = _fine_reoptimisation(run, winner.result, 2 * (points - 1) + 1)
        if fine.status.usable:
            sources.append((f"selected parts, fine N_p={2 * (points - 1) + 1}", fine))
    return sources


def _fine_reoptimisation(run: _Run, result: SolveResult, points: int) -> SolveResult:
    inputs = run.inputs
    transcription = dataclasses.replace(inputs.setup.transcription, points=points)
    setup = dataclasses.replace(inputs.setup, transcription=transcription)
    return optimise_trajectories(
        inputs.robot,
        inputs.tasks,
        result.actuators,
        setup=setup,
        warm_start=result,
        cancel=run.cancel,
    )


def _bom_stage(run: _Run, workers: int | None, cluster: str | None) -> tuple:
    """The bill of materials of the winner and the runners-up."""
    if run.selection is None or run.selection.winner is None:
        return "skipped", 0, {"reason": "no selected parts"}, {}
    candidates = run.selection.candidates[:BOM_CANDIDATES]
    run.bom_csv = bom_csv(candidates, joint_names=run.inputs.robot.joint_names)
    if run.store is not None and run.run_id is not None:
        run.store.add_file(run.run_id, "bom.csv", run.bom_csv)
    return "finished", 0, {"ranks": [c.rank for c in candidates]}, {}


_STAGES: tuple[tuple[Stage, Callable[..., tuple]], ...] = (
    (Stage.CODESIGN, _codesign_stage),
    (Stage.COMPARE, _compare_stage),
    (Stage.SELECT, _select_stage),
    (Stage.SIMULATE, _simulate_stage),
    (Stage.BOM, _bom_stage),
)
