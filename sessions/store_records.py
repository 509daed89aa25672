"""What the result store hands back: frozen records of runs, stages and iteration logs.

An iteration log is a tuple of the engine's own `codesign.ocp.results.IterationReport`s.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

from codesign.ocp.results import IterationReport
from sessions.errors import StoreError


class RunStatus(enum.StrEnum):
    """Where a run stands."""

    RUNNING = "running"
    FINISHED = "finished"
    FAILED = "failed"
    CANCELLED = "cancelled"
    INTERRUPTED = "interrupted"
    """The process died (crash, kill -9, power loss) while the run was `running`."""


def _number(value: Any) -> float:
    """A stored REAL; SQLite keeps NaN as NULL, so NULL reads back as NaN."""
    return math.nan if value is None else float(value)


def iteration_values(report: IterationReport) -> tuple[int | float | str, ...]:
    """An iteration as an `iterations` table row: (k, objective, inf_pr, inf_du, mu, alpha_pr,
    elapsed, solver)."""
    return (
        int(report.iteration),
        float(report.objective),
        float(report.primal_infeasibility),
        float(report.dual_infeasibility),
        float(report.barrier_parameter),
        float(report.step_size),
        float(report.elapsed),
        str(report.solver),
    )


def iteration_from_values(values: Sequence[Any]) -> IterationReport:
    """An iteration from a stored row, in `iteration_values`' order (NULL, SQLite's NaN, reads
    back as NaN)."""
    k, *numbers, solver = values
    return IterationReport(int(k), *(_number(v) for v in numbers), solver=str(solver))


class IterationBuffer:
    """Collect `IterationReport`s and write them in batches, one transaction per batch.

    Pass it as a solver's `on_iteration` callback; use it from one thread and as a context
    manager, so the last partial batch is written on exit.

    Args:
        write: Stores one batch (e.g. `ResultStore.record_iterations` bound to a run and stage).
        batch_size: Rows per batch.
        max_delay: Longest a row waits before it is written, s, so that other processes
            watching the store see progress.
    """

    def __init__(
        self,
        write: Callable[[list[IterationReport]], None],
        *,
        batch_size: int = 50,
        max_delay: float = 1.0,
    ) -> None:
        self._write, self._batch_size, self._max_delay = write, batch_size, max_delay
        self._pending: list[IterationReport] = []
        self._since = time.monotonic()

    def __call__(self, report: IterationReport) -> None:
        if not self._pending:
            self._since = time.monotonic()
        self._pending.append(report)
        waited = time.monotonic() - self._since
        if len(self._pending) >= self._batch_size or waited >= self._max_delay:
            self.flush()

    def flush(self) -> None:
        """Write whatever is pending."""
        if self._pending:
            batch, self._pending = self._pending, []
            self._write(batch)

    def __enter__(self) -> IterationBuffer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.flush()


def _time(text: str | None) -> datetime | None:
    return None if text is None else datetime.fromisoformat(text)


@dataclass(frozen=True, slots=True)
class RunInfo:
    """One run's header, as listed by `ResultStore.list_runs`."""

    COLUMNS: ClassVar[str] = (
        "id, session_name, status, started_at, finished_at, versions_json, note, hostname, pid"
    )

    run_id: int
    session_name: str
    status: RunStatus
    started_at: datetime
    """Start time, timezone-aware (UTC)."""
    finished_at: datetime | None
    """When `finish_run` was called; None while running or when interrupted."""
    versions: dict[str, str]
    note: str
    hostname: str
    pid: int

    @classmethod
    def from_row(cls, row: Sequence[Any]) -> RunInfo:
        """Build from a row selected with `COLUMNS`."""
        run_id, name, status, started, finished, versions, note, hostname, pid = row
        started_at = _time(started)
        assert started_at is not None  # NOT NULL in the schema
        return cls(
            run_id=int(run_id),
            session_name=name,
            status=RunStatus(status),
            started_at=started_at,
            finished_at=_time(finished),
            versions=json.loads(versions),
            note=note,
            hostname=hostname,
            pid=int(pid),
        )


@dataclass(frozen=True, slots=True, eq=False)
class StageRecord:
    """One finished stage of a run (arrays don't compare cleanly, hence no equality)."""

    name: str
    status: str
    started_at: datetime
    finished_at: datetime
    wall_s: float
    """Wall time, s."""
    iterations: int
    summary: dict[str, Any]
    arrays: dict[str, npt.NDArray[Any]]
    """Arrays by key, with the dtype and shape they were stored with."""

    @classmethod
    def from_row(cls, row: Sequence[Any], arrays: dict[str, npt.NDArray[Any]]) -> StageRecord:
        """Build from (stage, status, started_at, finished_at, wall_s, iterations, summary)."""
        name, status, started, finished, wall_s, iterations, summary = row
        return cls(
            name=name,
            status=status,
            started_at=datetime.fromisoformat(started),
            finished_at=datetime.fromisoformat(finished),
            wall_s=float(wall_s),
            iterations=int(iterations),
            summary=json.loads(summary),
            arrays=arrays,
        )


@dataclass(frozen=True, slots=True, eq=False)
class StoredRun:
    """Everything recorded for one run."""

    info: RunInfo
    spec_toml: str
    """The session's TOML text the run was started with."""
    stages: tuple[StageRecord, ...]
    """Finished stages, in the order they finished."""
    files: dict[str, str]
    """Attached text files (e.g. the BOM CSV) by name."""
    iterations: dict[str, tuple[IterationReport, ...]]
    """Iteration log per stage, in the order recorded (includes an unfinished stage's log)."""

    def stage(self, name: str) -> StageRecord:
        """The finished stage called `name`.

        Raises:
            KeyError: The run has no finished stage of that name.
        """
        for record in self.stages:
            if record.name == name:
                return record
        raise KeyError(name)


def json_default(value: Any) -> Any:
    """Make numpy values, paths, enums and dataclasses JSON-serialisable for summaries."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, Path | datetime):
        return str(value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.asdict(value)
    raise TypeError(f"summary value of type {type(value).__name__} is not JSON-serialisable")


def encode_array(run_id: int, stage: str, key: str, value: npt.ArrayLike) -> tuple[Any, ...]:
    """An `arrays` table row: C-order bytes plus dtype string (e.g. "<f8") and shape."""
    array = np.ascontiguousarray(value)
    if array.dtype.kind not in "biufc":
        raise StoreError(
            f"array {stage}/{key}: dtype {array.dtype} cannot be stored",
            hint="store numeric or boolean arrays only",
        )
    return (run_id, stage, key, array.dtype.str, json.dumps(array.shape), array.tobytes())


def decode_array(dtype: str, shape_json: str, data: bytes) -> npt.NDArray[Any]:
    """Rebuild a stored array (a writable copy)."""
    shape = tuple(json.loads(shape_json))
    return np.frombuffer(data, dtype=np.dtype(dtype)).reshape(shape).copy()
