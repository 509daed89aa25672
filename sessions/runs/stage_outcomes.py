"""What a pipeline stage reports: its status word, its outcome, and the events of a run.

One vocabulary for every stage's status (`StageStatus`): a solve's own status words for the
stages whose result is one solve (the co-design), and `finished`, `skipped`, `not_run`,
`no_feasible_design`, `cancelled`, `failed` for the others. These are the strings the result
store and `summary.json` carry.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np
import numpy.typing as npt

from codesign.ocp.results import IterationReport, SolveStatus


class Stage(StrEnum):
    """The pipeline's stages, in the order they run."""

    CODESIGN = "codesign"
    COMPARE = "compare"
    SELECT = "select"
    SIMULATE = "simulate"
    BOM = "bom"


class StageStatus(StrEnum):
    """How a stage ended."""

    CONVERGED = "converged"
    ACCEPTABLE = "acceptable"
    MAX_ITER = "max_iter"
    INFEASIBLE = "infeasible"
    RESTORATION_FAILED = "restoration_failed"
    EVALUATED = "evaluated"
    FINISHED = "finished"
    """Every unit of the stage ran (whatever each unit's own status)."""
    SKIPPED = "skipped"
    """Nothing to do (e.g. no co-design to simulate); later stages still run."""
    NOT_RUN = "not_run"
    """The stage refused to start its solves, its `reason` says why (selection: more catalogue
    designs than it may re-optimise); nothing is known of what they would have found."""
    NO_FEASIBLE_DESIGN = "no_feasible_design"
    """Component selection solved its designs and found none usable (or had no candidates)."""
    CANCELLED = "cancelled"
    FAILED = "failed"

    @classmethod
    def of_solve(cls, status: SolveStatus) -> StageStatus:
        """The stage status of a stage whose result is one solve: the solve's own word."""
        return cls(status.value)

    @property
    def stops_run(self) -> bool:
        """Whether the stages after this one cannot run."""
        return self in {StageStatus.CANCELLED, StageStatus.FAILED}


@dataclass(frozen=True, slots=True, eq=False)
class StageOutcome:
    """What one stage function returns; the pipeline stores it and times it."""

    status: StageStatus
    iterations: int = 0
    """Solver iterations the stage took (every solve it ran)."""
    summary: Mapping[str, Any] = field(default_factory=dict)
    """JSON-ready record of the stage (`sessions.runs.report`)."""
    arrays: Mapping[str, npt.NDArray[np.generic]] = field(default_factory=dict)
    """Arrays stored with the stage, by key."""

    @classmethod
    def skipped(cls, reason: str) -> StageOutcome:
        """A stage with nothing to do, and why."""
        return cls(StageStatus.SKIPPED, summary={"reason": reason})


@dataclass(frozen=True, slots=True)
class StageReport:
    """A stage as it ran: its status, effort and wall time."""

    stage: Stage
    status: StageStatus
    iterations: int
    wall_time: float
    """s."""
    reason: str = ""
    """Why a stage was skipped or found nothing (its summary's `reason`), for the user."""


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
    within_iteration: bool = False
    """The units of one solver iteration (a decomposed co-design's tasks at one trial design),
    counted from 0 again at each: no pace for the stage, and the batch output leaves them out
    (its iteration table follows the solve already)."""


TASKS_AT_TRIAL_DESIGN = "tasks solved at this outer iteration's design"
"""The message of the decomposed co-design's `StageProgress(within_iteration=True)`."""


@dataclass(frozen=True, slots=True)
class StageFinished:
    """A stage ended (or was skipped because an earlier one failed)."""

    stage: Stage
    status: StageStatus
    wall_time: float
    reason: str = ""
    """Why it was skipped, not run or found nothing (`StageReport.reason`)."""


@dataclass(frozen=True, slots=True)
class StagePhase:
    """What a stage is doing before its first iteration or unit, when that takes a while
    (building the solver, compiling C code, preparing the start point)."""

    stage: Stage
    description: str
    """E.g. "building the fatrop solver (once per problem size)"."""
    interruptible: bool = True
    """False while the stage cannot look at its cancel (inside one native call such as CasADi's
    nlpsol construction, until its first iteration): a caller that can end the process should
    do so at once on a cancel, nothing is lost."""
    estimate: float | None = None
    """Rough wall time of the stage's solve, s (`codesign.ocp.size`); None: no estimate."""
    solver: str = ""
    """The solver whose iterations follow ("fatrop", "ipopt"; "" when none)."""


PipelineEvent = StageStarted | StageIteration | StageProgress | StageFinished | StagePhase
EventCallback = Callable[[PipelineEvent], None]
