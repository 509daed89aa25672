"""Where each task's variables sit in the NLP's decision vector.

Per task, in order: q (N_p nodes x nv), v (N_p x nv), a (N_p - 1 x nv), tau_m (N_p - 1 x nv) and
the final time T; node values are contiguous, so a node's joints sit side by side. The design
gamma (2 nv) comes last when it is free.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import numpy.typing as npt


@dataclass(frozen=True, slots=True)
class SplitVariables:
    """Symbolic views of the decision vector, tasks side by side (columns)."""

    q_now: ca.MX
    q_next: ca.MX
    v_now: ca.MX
    v_next: ca.MX
    a: ca.MX
    tau: ca.MX
    q_final: ca.MX
    durations: ca.MX
    """Shape (1, N_t)."""
    interval_duration: ca.MX
    """Each interval's task duration T, shape (1, N_t (N_p - 1))."""
    design: ca.MX | None


@dataclass(frozen=True, slots=True)
class NlpLayout:
    """Index arithmetic of the decision vector."""

    nv: int
    tasks: int
    points: int
    with_design: bool

    @property
    def per_task(self) -> int:
        """Variables per task."""
        return self.nv * (2 * self.points + 2 * (self.points - 1)) + 1

    @property
    def size(self) -> int:
        """Length of the decision vector."""
        return self.tasks * self.per_task + (2 * self.nv if self.with_design else 0)

    @property
    def intervals(self) -> int:
        """Collocation intervals over all tasks."""
        return self.tasks * (self.points - 1)

    def empty(self, value: float) -> npt.NDArray[np.float64]:
        """A decision-sized vector filled with `value`."""
        return np.full(self.size, value, dtype=float)

    def _block(self, task: int, offset: int, length: int) -> slice:
        start = task * self.per_task + offset
        return slice(start, start + length)

    def q(self, task: int) -> slice:
        """Positions of one task."""
        return self._block(task, 0, self.nv * self.points)

    def v(self, task: int) -> slice:
        """Speeds of one task."""
        return self._block(task, self.nv * self.points, self.nv * self.points)

    def a(self, task: int) -> slice:
        """Accelerations of one task."""
        return self._block(task, 2 * self.nv * self.points, self.nv * (self.points - 1))

    def tau(self, task: int) -> slice:
        """Motor torques of one task."""
        offset = 2 * self.nv * self.points + self.nv * (self.points - 1)
        return self._block(task, offset, self.nv * (self.points - 1))

    def duration(self, task: int) -> int:
        """Index of one task's final time."""
        return task * self.per_task + self.per_task - 1

    def design(self) -> slice:
        """The design gamma."""
        start = self.tasks * self.per_task
        return slice(start, start + 2 * self.nv)

    def node(self, block: slice, k: int) -> slice:
        """Node k's joints within a q/v/a/tau block."""
        start = block.start + k * self.nv
        return slice(start, start + self.nv)

    def split(self, x: ca.MX) -> SplitVariables:
        """Symbolic matrices (nv rows, one column per interval or task) of the decision vector."""
        n, points = self.nv, self.points
        qs = [ca.reshape(x[self.q(i)], n, points) for i in range(self.tasks)]
        vs = [ca.reshape(x[self.v(i)], n, points) for i in range(self.tasks)]
        durations = [x[self.duration(i)] for i in range(self.tasks)]
        return SplitVariables(
            q_now=ca.horzcat(*[q[:, :-1] for q in qs]),
            q_next=ca.horzcat(*[q[:, 1:] for q in qs]),
            v_now=ca.horzcat(*[v[:, :-1] for v in vs]),
            v_next=ca.horzcat(*[v[:, 1:] for v in vs]),
            a=ca.horzcat(*[ca.reshape(x[self.a(i)], n, points - 1) for i in range(self.tasks)]),
            tau=ca.horzcat(*[ca.reshape(x[self.tau(i)], n, points - 1) for i in range(self.tasks)]),
            q_final=ca.horzcat(*[q[:, -1] for q in qs]),
            durations=ca.horzcat(*durations),
            interval_duration=ca.horzcat(*[ca.repmat(t, 1, points - 1) for t in durations]),
            design=x[self.design()] if self.with_design else None,
        )

    def unpack_task(
        self, x: npt.NDArray[np.float64], task: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
        """(q, v, a, tau_m, T) of one task from a numeric decision vector, node-major arrays."""
        n = self.nv
        return (
            x[self.q(task)].reshape(self.points, n).copy(),
            x[self.v(task)].reshape(self.points, n).copy(),
            x[self.a(task)].reshape(self.points - 1, n).copy(),
            x[self.tau(task)].reshape(self.points - 1, n).copy(),
            float(x[self.duration(task)]),
        )
