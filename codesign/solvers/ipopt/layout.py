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
    interval_design: ca.MX | None = None
    """Lifted layouts: each interval's design copy, shape (2 nv, N_t (N_p - 1))."""
    copy_links: ca.MX | None = None
    """Lifted layouts: equalities chaining each task's per-interval copies to T and gamma."""


@dataclass(frozen=True, slots=True)
class NlpLayout:
    """Index arithmetic of the decision vector."""

    nv: int
    tasks: int
    points: int
    with_design: bool
    lifted: bool = False
    """Give every interval its own copy of T (and gamma), chained by equalities.

    The shared variables then touch only their neighbours, so the KKT matrix stays banded
    instead of carrying dense rows and columns through every task.
    """

    @property
    def copy_width(self) -> int:
        """Variables in one interval's copy of (T, gamma); 0 when not lifted."""
        if not self.lifted:
            return 0
        return 1 + (2 * self.nv if self.with_design else 0)

    @property
    def per_task(self) -> int:
        """Variables per task."""
        copies = (self.points - 1) * self.copy_width
        return self.nv * (2 * self.points + 2 * (self.points - 1)) + copies + 1

    def copies(self, task: int) -> slice:
        """One task's per-interval copies of (T, gamma), interval after interval."""
        offset = 2 * self.nv * self.points + 2 * self.nv * (self.points - 1)
        return self._block(task, offset, (self.points - 1) * self.copy_width)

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
        design = x[self.design()] if self.with_design else None
        interval_duration = ca.horzcat(*[ca.repmat(t, 1, points - 1) for t in durations])
        interval_design, links = None, None
        if self.lifted:
            interval_duration, interval_design, links = self._lifted(x, durations, design)
        return SplitVariables(
            q_now=ca.horzcat(*[q[:, :-1] for q in qs]),
            q_next=ca.horzcat(*[q[:, 1:] for q in qs]),
            v_now=ca.horzcat(*[v[:, :-1] for v in vs]),
            v_next=ca.horzcat(*[v[:, 1:] for v in vs]),
            a=ca.horzcat(*[ca.reshape(x[self.a(i)], n, points - 1) for i in range(self.tasks)]),
            tau=ca.horzcat(*[ca.reshape(x[self.tau(i)], n, points - 1) for i in range(self.tasks)]),
            q_final=ca.horzcat(*[q[:, -1] for q in qs]),
            durations=ca.horzcat(*durations),
            interval_duration=interval_duration,
            design=design,
            interval_design=interval_design,
            copy_links=links,
        )

    def _lifted(
        self, x: ca.MX, durations: list[ca.MX], design: ca.MX | None
    ) -> tuple[ca.MX, ca.MX | None, ca.MX]:
        width, intervals = self.copy_width, self.points - 1
        blocks = [ca.reshape(x[self.copies(i)], width, intervals) for i in range(self.tasks)]
        links = []
        for task, block in enumerate(blocks):
            shared = durations[task] if design is None else ca.vertcat(durations[task], design)
            links.append(block[:, 0] - shared)
            links.append(ca.vec(block[:, 1:] - block[:, :-1]))
        copies = ca.horzcat(*blocks)
        interval_design = copies[1:, :] if self.with_design else None
        return copies[0, :], interval_design, ca.vertcat(*links)

    def spread_copies(self, vector: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Fill each task's interval copies with its T and the design entries of `vector`.

        Used alike for bounds, initial guesses and scales, so copies always match what they copy.
        """
        if not self.lifted:
            return vector
        design = vector[self.design()] if self.with_design else np.zeros(0)
        for task in range(self.tasks):
            shared = np.concatenate([[vector[self.duration(task)]], design])
            vector[self.copies(task)] = np.tile(shared, self.points - 1)
        return vector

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
