"""Relays each IPOPT iteration to a Python callback and lets it cancel the solve.

CasADi calls `iteration_callback` once per IPOPT iteration, after IPOPT has logged it; the
solver's `stats()` already hold that iteration's objective, infeasibilities, barrier parameter
and step, so the report carries IPOPT's own numbers rather than recomputed ones.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import casadi as ca

from codesign.ocp.results import IterationReport


class IterationRelay(ca.Callback):
    """A `casadi.Callback` with the nlpsol output signature."""

    def __init__(self, size_x: int, size_g: int) -> None:
        ca.Callback.__init__(self)
        self._size_x, self._size_g = size_x, size_g
        self._solver: ca.Function | None = None
        self.reset(None, None, time.perf_counter())
        self.construct("iteration_relay", {})

    def reset(
        self,
        on_iteration: Callable[[IterationReport], None] | None,
        cancel: Callable[[], bool] | None,
        started: float,
    ) -> None:
        """Point the relay at the next solve's callbacks (compiled solvers are reused)."""
        self._on_iteration, self._cancel, self._started = on_iteration, cancel, started
        self.reports: list[IterationReport] = []
        self.callback_error: BaseException | None = None

    def attach(self, solver: ca.Function) -> None:
        """Give the relay the solver whose statistics it reads."""
        self._solver = solver

    @property
    def log(self) -> tuple[IterationReport, ...]:
        """Every iteration seen so far."""
        return tuple(self.reports)

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        name = ca.nlpsol_out(i)
        sizes = {
            "f": 1,
            "x": self._size_x,
            "lam_x": self._size_x,
            "g": self._size_g,
            "lam_g": self._size_g,
        }
        if name in sizes:
            return ca.Sparsity.dense(sizes[name])
        return ca.Sparsity(0, 0)

    def eval(self, arg: list) -> list[int]:
        report = self._latest()
        if report is not None:
            self.reports.append(report)
            if self._on_iteration is not None:
                try:
                    self._on_iteration(report)
                except Exception as error:
                    self.callback_error = error
                    return [1]
        stop = self._cancel is not None and self._cancel()
        return [1 if stop else 0]

    def _latest(self) -> IterationReport | None:
        if self._solver is None:
            return None
        history = self._solver.stats().get("iterations", {})
        objective = history.get("obj", [])
        if not objective:
            return None
        k = len(objective) - 1
        return IterationReport(
            iteration=k,
            objective=float(objective[k]),
            primal_infeasibility=float(history["inf_pr"][k]),
            dual_infeasibility=float(history["inf_du"][k]),
            barrier_parameter=float(history["mu"][k]),
            step_size=float(history["alpha_pr"][k]),
            elapsed=time.perf_counter() - self._started,
        )
