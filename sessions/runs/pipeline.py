"""The whole designer run, stage by stage: co-design, comparison, selection, simulation, BOM.

Both front ends call `run_pipeline`; it reports progress through events (never touching a UI)
and, given a result store, commits each finished stage in its own transaction so an interrupted
run keeps everything that finished before it. One worker pool serves every stage of the run, so
worker processes start (and build their solvers) once.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Collection
from contextlib import ExitStack
from dataclasses import dataclass

from codesign.ocp.results import SolveResult
from codesign.parallel import WorkerPool
from codesign.selection.candidates import SelectionResult
from codesign.simulation.reports import SimulationReport
from codesign.solvers.native import fallback_notices
from codesign.studies.compare import Case, CaseComparison, StartedCases
from codesign.studies.multistart import MultistartSpread
from sessions.engine_names import in_session_terms
from sessions.runs.inputs import ProblemInputs, problem_inputs
from sessions.runs.reach_check import refuse_out_of_reach
from sessions.runs.run_state import RunState
from sessions.runs.stage_outcomes import (
    TASKS_AT_TRIAL_DESIGN,
    EventCallback,
    PipelineEvent,
    Stage,
    StageFinished,
    StageIteration,
    StageOutcome,
    StagePhase,
    StageProgress,
    StageReport,
    StageStarted,
    StageStatus,
)
from sessions.runs.stages import BOM_CANDIDATES, STAGES
from sessions.spec import SessionSpec
from sessions.store import ResultStore, software_versions
from sessions.store_records import RunStatus
from sessions.toml_io import dump_session

__all__ = [
    "BOM_CANDIDATES",
    "TASKS_AT_TRIAL_DESIGN",
    "EventCallback",
    "PipelineEvent",
    "PipelineOutcome",
    "Stage",
    "StageFinished",
    "StageIteration",
    "StagePhase",
    "StageProgress",
    "StageReport",
    "StageStarted",
    "StageStatus",
    "run_pipeline",
]

PRELOAD = (
    "codesign.studies.compare",
    "codesign.studies.multistart",
    "codesign.selection.reoptimise",
    "codesign.simulation.closed_loop",
)
"""The modules of the run's work units, imported by each worker as it starts."""


@dataclass(frozen=True, slots=True, eq=False)
class PipelineOutcome:
    """What a run produced; stages that did not run are None."""

    status: RunStatus
    run_id: int | None
    inputs: ProblemInputs
    codesign: SolveResult | None = None
    multistart: MultistartSpread | None = None
    """The spread of the co-design's starts, when it had more than one."""
    comparison: CaseComparison | None = None
    simulation: SimulationReport | None = None
    selection: SelectionResult | None = None
    bom_csv: str | None = None
    """The BOM of the winner and runners-up (`BOM_CANDIDATES` ranks), as CSV text."""
    simulations: tuple[tuple[str, SimulationReport], ...] = ()
    """Every simulation check (co-design, selected parts, finer grid), labelled."""
    stages: tuple[StageReport, ...] = ()
    """Every stage that ran, in run order."""

    @property
    def stage_status(self) -> tuple[tuple[Stage, StageStatus, float], ...]:
        """(stage, status, wall time in s) for every stage that ran."""
        return tuple((r.stage, r.status, r.wall_time) for r in self.stages)


def run_pipeline(
    spec: SessionSpec,
    *,
    store: ResultStore | None = None,
    skip: Collection[Stage | Case] = (),
    on_event: EventCallback | None = None,
    cancel: Callable[[], bool] | None = None,
    workers: int | None = None,
    cluster: str | None = None,
    pool: WorkerPool | None = None,
    on_warnings: Callable[[tuple[str, ...]], None] | None = None,
) -> PipelineOutcome:
    """Run every stage not in `skip`; bad input raises CodesignError before any solve.

    The engine's errors are raised in the session's terms (`sessions.engine_names`).
    `on_warnings` receives the warnings known before any solve (`ProblemInputs.warnings`: the
    robot's, the fits' range at the initial design, a baseline peak beyond the catalogue's
    strongest pair), once, before the first stage starts: a user can stop a long run at once.

    A robot the catalogue cannot hold against gravity is bad input when the selection stage
    runs (`sessions.runs.reach_check.OutOfReachError`, before the run is stored), a warning in
    `ProblemInputs.warnings` when it is skipped.

    `skip` may also name comparison cases (e.g. `Case.SINGLE_TASK`, the slowest: one
    co-design per task), which the compare stage then leaves out. Stages share `pool` (left
    open) or a pool of `workers` processes opened for the run; independent co-designs go to the
    Dask `cluster` when one is given. The comparison's cases 2 and 4 need no co-design, so they
    are handed to the workers before it (`StartedCases`): all workers but one solve them while
    this process solves the co-design, and the compare stage collects what is left.
    """
    with in_session_terms():
        return _run_pipeline(
            spec, store, skip, on_event, cancel, workers, cluster, pool, on_warnings
        )


def _run_pipeline(
    spec: SessionSpec,
    store: ResultStore | None,
    skip: Collection[Stage | Case],
    on_event: EventCallback | None,
    cancel: Callable[[], bool] | None,
    workers: int | None,
    cluster: str | None,
    pool: WorkerPool | None,
    on_warnings: Callable[[tuple[str, ...]], None] | None,
) -> PipelineOutcome:
    inputs = problem_inputs(spec, selection=Stage.SELECT not in skip)
    reach_warnings = refuse_out_of_reach(inputs, selecting=Stage.SELECT not in skip)
    if reach_warnings:
        inputs = dataclasses.replace(inputs, warnings=(*inputs.warnings, *reach_warnings))
    if on_warnings is not None and inputs.warnings:
        on_warnings(inputs.warnings)
    with ExitStack() as closing:
        if pool is None:
            pool = closing.enter_context(WorkerPool(workers, preload=PRELOAD))
            if cluster is None:
                pool.start()  # workers start while this process solves the co-design
        spread = pool if cluster is None else WorkerPool(cluster=cluster)
        run_id = (
            store.start_run(dump_session(spec), spec.name, software_versions())
            if store is not None
            else None
        )
        run = RunState(inputs, store, run_id, on_event, cancel, pool, spread, workers)
        run.cases = tuple(case for case in Case if case not in skip)
        if Stage.COMPARE not in skip:  # its cases 2 and 4 need no co-design: start them now
            run.started_cases = StartedCases(inputs.problem, run.cases, spread)
            closing.callback(run.started_cases.cancel)
        status = _run_stages(run, skip)
    return PipelineOutcome(
        status=status,
        run_id=run_id,
        inputs=inputs,
        codesign=run.codesign,
        multistart=run.multistart,
        comparison=run.comparison,
        simulation=run.simulation,
        selection=run.selection,
        bom_csv=run.bom_csv,
        simulations=tuple(run.simulations),
        stages=tuple(run.reports),
    )


def _run_stages(run: RunState, skip: Collection[Stage | Case]) -> RunStatus:
    """Every stage in turn until one stops the run; the run's status, recorded in the store."""
    status = RunStatus.FINISHED
    try:
        for stage, action in STAGES:
            if stage in skip:
                continue
            if run.cancelled():
                status = RunStatus.CANCELLED
                break
            if not _run_stage(run, stage, action):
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
        if run.store is not None and run.run_id is not None:
            run.store.finish_run(run.run_id, status)
    return status


def _run_stage(run: RunState, stage: Stage, action: Callable[[RunState], StageOutcome]) -> bool:
    """Run one stage and commit it; False when the run cannot go on."""
    run.emit(StageStarted(stage))
    started = time.perf_counter()
    with fallback_notices(lambda message: run.emit(StageProgress(stage, 0, 1, message))):
        outcome = action(run)
    wall = time.perf_counter() - started
    if run.store is not None and run.run_id is not None:
        run.store.finish_stage(
            run.run_id,
            stage.value,
            outcome.status.value,
            wall,
            outcome.iterations,
            outcome.summary,
            outcome.arrays,
        )
    reason = str(outcome.summary.get("reason", ""))
    run.reports.append(StageReport(stage, outcome.status, outcome.iterations, wall, reason))
    run.emit(StageFinished(stage, outcome.status, wall, reason))
    # "skipped" (nothing to do, e.g. no co-design to simulate) lets later stages run.
    return not outcome.status.stops_run and not run.cancelled()
