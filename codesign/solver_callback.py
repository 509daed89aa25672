"""Relays each IPOPT iteration to a Python callback and lets it cancel the solve.

CasADi calls `iteration_callback` once per IPOPT iteration, after IPOPT has logged it; the
solver's `stats()` already hold that iteration's objective, infeasibilities, barrier parameter
and step, so the report carries IPOPT's own numbers rather than recomputed ones.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import casadi as ca
import numpy as np

from codesign.results import IterationReport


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


class IterationProbe(ca.Callback):
    """Reports fatrop's iterations: a function of x, returning 0, placed in the Hessian.

    fatrop has no iteration callback, but evaluates the Lagrangian Hessian once per iteration;
    the stage NLP adds `probe(x)` (always 0) to the objective multiplier there. Each call
    records the objective and the worst bound or constraint violation at x, computed here from
    the NLP's own functions (fatrop's dual infeasibility, barrier parameter and step are not
    exposed, so those fields are NaN). A cancel request makes the probe return NaN, which
    fatrop cannot step through, so it stops within an iteration; the last iterate is kept.
    """

    def __init__(self, size_x: int) -> None:
        ca.Callback.__init__(self)
        self._size_x = size_x
        self._objective: ca.Function | None = None
        self._constraints: ca.Function | None = None
        self.reset(None, None, time.perf_counter(), None)
        self.construct("iteration_probe", {})

    def attach(self, objective: ca.Function, constraints: ca.Function) -> None:
        """The NLP's objective and constraint functions of (x, p)."""
        self._objective, self._constraints = objective, constraints

    def reset(
        self,
        on_iteration: Callable[[IterationReport], None] | None,
        cancel: Callable[[], bool] | None,
        started: float,
        parameters: object,
    ) -> None:
        """Point the probe at the next solve (compiled solvers are reused)."""
        self._on_iteration, self._cancel, self._started = on_iteration, cancel, started
        self._parameters = parameters
        self.reports: list[IterationReport] = []
        self.callback_error: BaseException | None = None
        self.cancelled = False
        self.last_x: object | None = None

    def set_bounds(self, lbx: object, ubx: object, lbg: object, ubg: object) -> None:
        """Bounds of the scaled problem, for the primal infeasibility."""
        self._bounds = (np.asarray(lbx), np.asarray(ubx), np.asarray(lbg), np.asarray(ubg))

    @property
    def log(self) -> tuple[IterationReport, ...]:
        """Every iteration seen so far."""
        return tuple(self.reports)

    def get_n_in(self) -> int:
        return 1

    def get_n_out(self) -> int:
        return 1

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self._size_x)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(1)

    def eval(self, arg: list) -> list[float]:
        if self.cancelled or self.callback_error is not None:
            return [float("nan")]
        x = np.asarray(arg[0], dtype=float).ravel()
        self.last_x = x.copy()
        report = self._report(x)
        self.reports.append(report)
        if self._on_iteration is not None:
            try:
                self._on_iteration(report)
            except Exception as error:
                self.callback_error = error
                return [float("nan")]
        if self._cancel is not None and self._cancel():
            self.cancelled = True
            return [float("nan")]
        return [0.0]

    def _report(self, x: np.ndarray) -> IterationReport:
        objective, violation = float("nan"), float("nan")
        if self._objective is not None and self._constraints is not None:
            objective = float(self._objective(x, self._parameters))
            g = np.asarray(self._constraints(x, self._parameters), dtype=float).ravel()
            lbx, ubx, lbg, ubg = self._bounds
            violation = float(
                max(
                    np.max(np.maximum(lbx - x, x - ubx), initial=0.0),
                    np.max(np.maximum(lbg - g, g - ubg), initial=0.0),
                )
            )
        return IterationReport(
            iteration=len(self.reports),
            objective=objective,
            primal_infeasibility=violation,
            dual_infeasibility=float("nan"),
            barrier_parameter=float("nan"),
            step_size=float("nan"),
            elapsed=time.perf_counter() - self._started,
        )
