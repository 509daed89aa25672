"""How large a session's problem is, from its spec alone: the co-design's size (tasks,
points, joints, solver, copies in memory) and the solves it repeats beside it (held-out
validation, multistart, selection), each refused above its cap (`codesign.ocp.workload`)."""

from __future__ import annotations

import dataclasses

from codesign.ocp.size import ProblemSize
from codesign.ocp.workload import (
    MAX_MULTISTART,
    MAX_SELECTION_SOLVES,
    MAX_VALIDATION_TASKS,
    Workload,
    check_workload,
)
from codesign.parallel import default_workers
from codesign.solvers.methods import auto_method
from codesign.studies.validation import VALIDATED_DESIGNS
from sessions.spec import SessionSpec

VALIDATION_KNOB = "--validate-tasks/tasks.validation_count"


def session_workloads(
    spec: SessionSpec, joints: int, *, selection: bool = True
) -> tuple[Workload, ...]:
    """The solves `spec` repeats beside its co-design: held-out validation tasks (each for
    every validated design), multistart co-designs (on the screening grid when there is one),
    and, when `selection` runs, the selection's designs on every task."""
    size = session_size(spec, joints, workers=1)
    # one task alone is a single NLP whatever method the co-design uses
    one_task = dataclasses.replace(size, tasks=1, copies=1, method="monolithic")
    screening = 3 <= spec.solver.multistart_points < spec.transcription.points
    start = dataclasses.replace(size, points=spec.solver.multistart_points) if screening else size
    tasks = spec.tasks.count
    workloads = (
        Workload(
            VALIDATION_KNOB, spec.tasks.validation_count, MAX_VALIDATION_TASKS, one_task,
            solves_per_count=len(VALIDATED_DESIGNS),
        ),
        Workload(
            "solver.multistart", spec.solver.multistart, MAX_MULTISTART, start, codesigns=True
        ),
    )  # fmt: skip
    if not selection:
        return workloads
    designs = Workload(
        "selection.max_designs", spec.selection.max_designs,
        max(MAX_SELECTION_SOLVES // max(tasks, 1), 1), one_task, solves_per_count=tasks,
    )  # fmt: skip
    return (*workloads, designs)


def check_session_workloads(
    spec: SessionSpec, joints: int, *, workers: int | None = None, selection: bool = True
) -> None:
    """Refuse a session that repeats too many solves (`codesign.ocp.workload`); the selection's
    only when `selection` runs (a run that skips it, e.g. 1,000 tasks on a cluster, is not
    refused for it).

    Raises:
        TaskError: A count is above its cap or its rough time above the limit; the message
            names the key and the time estimate.
    """
    for workload in session_workloads(spec, joints, selection=selection):
        check_workload(workload, workers=workers or default_workers())


def session_size(spec: SessionSpec, joints: int, *, workers: int | None = None) -> ProblemSize:
    """The co-design `spec` runs on a robot with `joints` joints.

    Args:
        spec: The session, overrides applied.
        joints: nv of the session's robot.
        workers: Local worker processes the run may use (None: one per core); with multistart
            the extra starts run that many at a time beside the first one's process (when
            they are screened on a coarser grid, the full co-design runs alone).
    """
    starts, count = spec.solver.multistart, workers or default_workers()
    parallel = min(count, starts - 1) if starts > 1 and count > 1 else 0
    if 3 <= spec.solver.multistart_points < spec.transcription.points:
        parallel = 0  # screening: coarse co-designs first, then the one full one alone
    method = spec.solver.codesign_method
    if method == "auto":
        method = auto_method(spec.tasks.count, joints)
    return ProblemSize(
        tasks=spec.tasks.count,
        points=spec.transcription.points,
        joints=joints,
        solver=spec.solver.codesign_solver,
        copies=1 + parallel,
        method=method if spec.solver.codesign_solver == "fatrop" else "monolithic",
        workers=count,
    )
