"""The multi-task co-design as one chain of OCP stages, in the order fatrop needs.

The state of every stage is x = (q, v, T, c): T the task's final time, carried along unchanged,
and c what else the chain carries: in co-design the design gamma (2 nv, unchanged from stage to
stage), with the actuators fixed the running sums of a rated solve's RMS rows (nv, or none;
`codesign.solvers.fatrop.fixed`). A task's N_p - 1 collocation intervals are grouped into *interval*
stages of `steps` intervals each (the last may be shorter); their controls are the accelerations
of those intervals, and their dynamics are that many semi-implicit Euler steps. The motor
torques are not variables: inverse dynamics gives them from (q, v, a), which is what the
torque-defect rows said anyway. A task's last node is a *boundary* stage whose only control is
the next task's final time and whose dynamics jump to the next task's start; the last task's last
node is the *final* stage, without control.

Why this shape: fatrop's Riccati recursion costs about (nx + nu)^3 per stage, and CasADi's
fatrop interface spends time quadratic in the number of stages setting itself up. Two intervals
per stage with the torques eliminated gives nx + nu = 19 for two intervals, where one interval
per stage with torques as controls gave 19 for one.

Decision vector: stage after stage, each as [x_k, u_k]. Constraint rows: stage after stage,
each as [x_{k+1} - F_k(x_k, u_k) (nx rows, none for the final stage); path rows].
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

from codesign.ocp.transcription import LIMIT_ROWS_PER_JOINT

IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class StageLayout:
    """Index arithmetic of the stage chain."""

    nv: int
    tasks: int
    points: int
    steps: int = 2
    """Collocation intervals per interval stage."""
    limited: int | None = None
    """Joints with position limits (bound rows at inner nodes); None = all nv."""
    carried: int | None = None
    """Size of the state's block after T; None = the design gamma's 2 nv."""

    @property
    def carried_size(self) -> int:
        """Entries of the state after T."""
        return 2 * self.nv if self.carried is None else self.carried

    @property
    def nx(self) -> int:
        """State size: q, v (nv each), T, then the carried block (gamma: 2 nv)."""
        return 2 * self.nv + 1 + self.carried_size

    @cached_property
    def segments(self) -> tuple[int, ...]:
        """Intervals in each interval stage of one task."""
        intervals = self.points - 1
        full, rest = divmod(intervals, self.steps)
        return (self.steps,) * full + ((rest,) if rest else ())

    @property
    def stages_per_task(self) -> int:
        """Interval stages plus the boundary (or final) stage."""
        return len(self.segments) + 1

    @property
    def stages(self) -> int:
        """Stages in the chain (fatrop's N + 1)."""
        return self.tasks * self.stages_per_task

    @cached_property
    def step_counts(self) -> IntArray:
        """Intervals of each stage (0 for boundary and final stages)."""
        return np.array([*self.segments, 0] * self.tasks, dtype=np.int64)

    @cached_property
    def start_nodes(self) -> IntArray:
        """Node index (within its task) at which each stage starts."""
        starts = np.concatenate([[0], np.cumsum(self.segments)]).astype(np.int64)
        return np.tile(starts, self.tasks)

    @property
    def limited_joints(self) -> int:
        """Joints whose position is bounded (continuous joints are not)."""
        return self.nv if self.limited is None else self.limited

    def path_rows(self, steps: int) -> int:
        """Path rows of an interval stage: `limit_rows`, then per inner node one position bound
        per limited joint and nv speed bounds."""
        return self.limit_rows(steps) + (self.limited_joints + self.nv) * (steps - 1)

    def limit_rows(self, steps: int) -> int:
        """Actuator limit rows of an interval stage: LIMIT_ROWS_PER_JOINT nv per interval."""
        return LIMIT_ROWS_PER_JOINT * self.nv * steps

    @cached_property
    def controls(self) -> IntArray:
        """Controls per stage."""
        counts = self.nv * self.step_counts
        boundary = self.step_counts == 0
        counts[boundary] = 1
        counts[-1] = 0
        return counts

    @cached_property
    def path_counts(self) -> IntArray:
        """Path rows per stage."""
        return np.array([self.path_rows(s) if s else 0 for s in self.step_counts], dtype=np.int64)

    @cached_property
    def offsets(self) -> IntArray:
        """First variable of each stage, and the vector length last."""
        return np.concatenate([[0], np.cumsum(self.nx + self.controls)]).astype(np.int64)

    @cached_property
    def row_offsets(self) -> IntArray:
        """First constraint row of each stage, and the row count last."""
        gaps = np.full(self.stages, self.nx, dtype=np.int64)
        gaps[-1] = 0
        return np.concatenate([[0], np.cumsum(gaps + self.path_counts)]).astype(np.int64)

    @property
    def size(self) -> int:
        """Length of the decision vector."""
        return int(self.offsets[-1])

    @property
    def rows(self) -> int:
        """Number of constraint rows."""
        return int(self.row_offsets[-1])

    def stage(self, task: int, index: int) -> int:
        """Global index of a task's index-th stage."""
        return task * self.stages_per_task + index

    def interval_stages(self, steps: int) -> IntArray:
        """Every interval stage of `steps` intervals, task after task."""
        return np.flatnonzero(self.step_counts == steps).astype(np.int64)

    @cached_property
    def boundary_stages(self) -> IntArray:
        """The last stage of every task but the last."""
        return np.array(
            [self.stage(i, self.stages_per_task - 1) for i in range(self.tasks - 1)],
            dtype=np.int64,
        )

    @property
    def final_stage(self) -> int:
        """The last stage of the last task."""
        return self.stages - 1

    def fatrop_structure(self) -> dict[str, object]:
        """The `N`, `nx`, `nu`, `ng` options of CasADi's fatrop interface."""
        return {
            "structure_detection": "manual",
            "N": self.stages - 1,
            "nx": [self.nx] * self.stages,
            "nu": self.controls.tolist(),
            "ng": self.path_counts.tolist(),
        }

    # -- index sets -----------------------------------------------------------------------------

    def state_indices(self, stages: IntArray) -> IntArray:
        """Variable indices of the states of `stages`, shape (nx, len(stages))."""
        return self.offsets[stages][None, :] + np.arange(self.nx)[:, None]

    def control_indices(self, stages: IntArray, count: int) -> IntArray:
        """Variable indices of the first `count` controls of `stages`, shape (count, len)."""
        return self.offsets[stages][None, :] + self.nx + np.arange(count)[:, None]

    def row_indices(self, stages: IntArray, count: int) -> IntArray:
        """Constraint rows of `stages` (gap rows first, then path rows), shape (count, len)."""
        return self.row_offsets[stages][None, :] + np.arange(count)[:, None]

    # -- one task's numeric slots ---------------------------------------------------------------

    def task_stages(self, task: int) -> IntArray:
        """The stages of one task, in order (the last is its boundary or final stage)."""
        return self.stage(task, 0) + np.arange(self.stages_per_task)

    def task_start_nodes(self) -> IntArray:
        """Node index of each of a task's stages."""
        return self.start_nodes[: self.stages_per_task]

    def q(self, task: int) -> IntArray:
        """Indices of one task's positions at its stage starts, shape (stages, nv)."""
        return self._state_slots(task, 0, self.nv)

    def v(self, task: int) -> IntArray:
        """Indices of one task's speeds at its stage starts, shape (stages, nv)."""
        return self._state_slots(task, self.nv, self.nv)

    def duration(self, task: int) -> IntArray:
        """Indices of one task's final-time copies, one per stage, shape (stages,)."""
        return self._state_slots(task, 2 * self.nv, 1)[:, 0]

    def design(self, task: int = 0) -> IntArray:
        """Indices of the carried block (the design copies) of one task's stages, shape
        (stages, carried_size)."""
        return self._state_slots(task, 2 * self.nv + 1, self.carried_size)

    def a(self, task: int) -> IntArray:
        """Indices of one task's accelerations, interval after interval, shape (N_p - 1, nv)."""
        blocks = [
            int(self.offsets[stage]) + self.nx + np.arange(steps * self.nv).reshape(steps, self.nv)
            for stage, steps in zip(self.task_stages(task), self.segments, strict=False)
        ]
        return np.vstack(blocks)

    def next_duration(self, task: int) -> int:
        """Index of the control at the end of `task` that carries task + 1's final time."""
        return int(self.offsets[self.task_stages(task)[-1]] + self.nx)

    def _state_slots(self, task: int, start: int, width: int) -> IntArray:
        stages = self.task_stages(task)
        return self.offsets[stages][:, None] + start + np.arange(width)[None, :]
