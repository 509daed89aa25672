"""One task's index sets in the stage chain (`StageLayout`), worked out once per layout.

Every solve maps its description onto the chain (`codesign.solvers.fatrop.chain`) and reads its
solution back through the same few index sets per task. Computed from the layout each time they
cost about 0.3 ms of a one-task fixed-design solve (selection solves 400 of them per run); they
depend on the layout alone, so they are kept here per layout (a frozen, hashable dataclass).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from codesign.solvers.fatrop.layout import StageLayout

IntArray = npt.NDArray[np.int64]

CACHED_LAYOUTS = 16
"""Layouts kept (a process meets a few: the co-design's and the fixed-design chains')."""


@dataclass(frozen=True, slots=True, eq=False)
class TaskSlots:
    """The `StageLayout` index sets of one task (read-only arrays)."""

    q: IntArray
    """`StageLayout.q`: positions at the stage starts, shape (stages, nv)."""
    v: IntArray
    """`StageLayout.v`, shape (stages, nv)."""
    a: IntArray
    """`StageLayout.a`: accelerations, interval after interval, shape (N_p - 1, nv)."""
    duration: IntArray
    """`StageLayout.duration`: the final-time copies, shape (stages,)."""
    carried: IntArray
    """`StageLayout.design`: the carried block of each stage, shape (stages, carried_size)."""
    next_duration: int | None
    """`StageLayout.next_duration`: the control holding the next task's T; None for the last."""


@dataclass(frozen=True, slots=True, eq=False)
class ChainSlots:
    """Every task's `TaskSlots`, and the node indices one task's trajectory is rebuilt on."""

    tasks: tuple[TaskSlots, ...]
    stage_nodes: IntArray
    """Node of each stage start within its task (`StageLayout.task_start_nodes`), the task's
    last node last."""
    inner_nodes: tuple[IntArray, ...]
    """Entry k - 1: the k-th node after each stage start that lies inside its stage (the nodes an
    Euler step fills in, k = 1, 2, ...)."""


@lru_cache(maxsize=CACHED_LAYOUTS)
def chain_slots(layout: StageLayout) -> ChainSlots:
    """The index sets of `layout` (computed once per layout and process)."""
    tasks = tuple(
        TaskSlots(
            q=_frozen(layout.q(task)),
            v=_frozen(layout.v(task)),
            a=_frozen(layout.a(task)),
            duration=_frozen(layout.duration(task)),
            carried=_frozen(layout.design(task)),
            next_duration=layout.next_duration(task) if task < layout.tasks - 1 else None,
        )
        for task in range(layout.tasks)
    )
    starts = _frozen(layout.task_start_nodes())
    steps = np.asarray(layout.segments, dtype=np.int64)
    longest = int(steps.max(initial=0))
    inner = tuple(_frozen(starts[:-1][steps > k] + k) for k in range(1, longest))
    return ChainSlots(tasks, starts, inner)


def _frozen(indices: IntArray) -> IntArray:
    indices = np.array(indices, dtype=np.int64)
    indices.flags.writeable = False  # shared by every solve of the layout
    return indices
