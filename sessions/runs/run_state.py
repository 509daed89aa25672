"""The bookkeeping of one pipeline run while it runs: what each stage left for the next ones."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from codesign.ocp.results import IterationReport, SolveResult
from codesign.parallel import WorkerPool
from codesign.selection.candidates import SelectionResult
from codesign.simulation.reports import SimulationReport
from codesign.studies.compare import Case, CaseComparison, StartedCases
from codesign.studies.multistart import MultistartSpread
from sessions.runs.inputs import ProblemInputs
from sessions.runs.stage_outcomes import (
    EventCallback,
    PipelineEvent,
    Stage,
    StageIteration,
    StageReport,
)
from sessions.store import ResultStore
from sessions.store_records import IterationBuffer


@dataclass(slots=True)
class RunState:
    """Mutable state of one run (the pipeline's own; stages read and fill it)."""

    inputs: ProblemInputs
    store: ResultStore | None
    run_id: int | None
    on_event: EventCallback | None
    cancel: Callable[[], bool] | None
    pool: WorkerPool
    """The run's local worker processes, shared by every stage."""
    spread: WorkerPool
    """Where independent co-designs go (multistart, single-task case): the Dask cluster when
    the run has one, else `pool`."""
    workers: int | None = None
    """What the caller asked for (the selection settings record it)."""
    cases: tuple[Case, ...] = tuple(Case)
    started_cases: StartedCases | None = None
    """The comparison's cases handed to the workers when the run began."""
    reports: list[StageReport] = field(default_factory=list)
    codesign: SolveResult | None = None
    multistart: MultistartSpread | None = None
    comparison: CaseComparison | None = None
    simulation: SimulationReport | None = None
    selection: SelectionResult | None = None
    bom_csv: str | None = None
    simulations: list[tuple[str, SimulationReport]] = field(default_factory=list)

    def emit(self, event: PipelineEvent) -> None:
        if self.on_event is not None:
            self.on_event(event)

    def cancelled(self) -> bool:
        return self.cancel is not None and self.cancel()

    def iteration_sink(self, stage: Stage) -> IterationSink:
        buffer = (
            self.store.iteration_buffer(self.run_id, stage.value)
            if self.store is not None and self.run_id is not None
            else None
        )
        return IterationSink(stage, buffer, self.emit)


@dataclass(slots=True)
class IterationSink:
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
