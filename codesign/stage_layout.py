"""The multi-task co-design as one chain of OCP stages, in the order fatrop needs.

Every node of every task is a stage with the state x = (q, v, T, gamma) (T the task's final
time, gamma the design, both carried along unchanged). A task's first N_p - 1 nodes are
*interval* stages with the controls u = (a, tau_m) and the dynamics of semi-implicit Euler; its
last node is a *boundary* stage whose only control is the next task's final time, and whose
"dynamics" jump to the next task's start. The last task's last node is the *final* stage, with
no control. Tasks therefore meet only through the chained copies of gamma: every Hessian block
is one stage, and the KKT system is a banded chain a Riccati recursion factorises in time linear
in N_t (N_p - 1).

Decision vector: stage after stage, each as [x_k, u_k]. Constraint rows: stage after stage,
each as [x_{k+1} - F_k(x_k, u_k) (nx rows, none for the final stage); path rows (torque
defects and limits, interval stages only)].
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class StageLayout:
    """Index arithmetic of the stage chain."""

    nv: int
    tasks: int
    points: int

    @property
    def nx(self) -> int:
        """State size: q, v (nv each), T, gamma (2 nv)."""
        return 4 * self.nv + 1

    @property
    def nu(self) -> int:
        """Controls of an interval stage: a, tau_m."""
        return 2 * self.nv

    @property
    def path_rows(self) -> int:
        """Path rows of an interval stage: nv torque defects, 3 nv limit rows."""
        return 4 * self.nv

    @property
    def stages(self) -> int:
        """Stages in the chain (fatrop's N + 1)."""
        return self.tasks * self.points

    @cached_property
    def controls(self) -> IntArray:
        """Controls per stage."""
        per_task = [self.nu] * (self.points - 1) + [1]
        counts = np.array(per_task * self.tasks, dtype=np.int64)
        counts[-1] = 0
        return counts

    @cached_property
    def path_counts(self) -> IntArray:
        """Path rows per stage."""
        per_task = [self.path_rows] * (self.points - 1) + [0]
        return np.array(per_task * self.tasks, dtype=np.int64)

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

    def stage(self, task: int, node: int) -> int:
        """Stage index of a task's node."""
        return task * self.points + node

    @cached_property
    def interval_stages(self) -> IntArray:
        """Every interval stage, task after task."""
        nodes = np.arange(self.points - 1)
        return np.concatenate([self.stage(i, 0) + nodes for i in range(self.tasks)])

    @cached_property
    def boundary_stages(self) -> IntArray:
        """The last node of every task but the last."""
        return np.array([self.stage(i, self.points - 1) for i in range(self.tasks - 1)])

    @property
    def final_stage(self) -> int:
        """The last node of the last task."""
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

    # -- numeric vectors ------------------------------------------------------------------------

    def q(self, task: int) -> IntArray:
        """Indices of one task's positions, node-major, shape (N_p, nv)."""
        return self._node_slots(task, 0, self.nv)

    def v(self, task: int) -> IntArray:
        """Indices of one task's speeds, shape (N_p, nv)."""
        return self._node_slots(task, self.nv, self.nv)

    def duration(self, task: int) -> IntArray:
        """Indices of one task's final-time copies, one per node, shape (N_p,)."""
        return self._node_slots(task, 2 * self.nv, 1)[:, 0]

    def design(self, task: int = 0) -> IntArray:
        """Indices of the design copies of one task's nodes, shape (N_p, 2 nv)."""
        return self._node_slots(task, 2 * self.nv + 1, 2 * self.nv)

    def a(self, task: int) -> IntArray:
        """Indices of one task's accelerations, shape (N_p - 1, nv)."""
        return self._node_slots(task, self.nx, self.nv)[:-1]

    def tau(self, task: int) -> IntArray:
        """Indices of one task's motor torques, shape (N_p - 1, nv)."""
        return self._node_slots(task, self.nx + self.nv, self.nv)[:-1]

    def next_duration(self, task: int) -> int:
        """Index of the control at the end of `task` that carries task + 1's final time."""
        return int(self.offsets[self.stage(task, self.points - 1)] + self.nx)

    def _node_slots(self, task: int, start: int, width: int) -> IntArray:
        stages = self.stage(task, 0) + np.arange(self.points)
        return self.offsets[stages][:, None] + start + np.arange(width)[None, :]
