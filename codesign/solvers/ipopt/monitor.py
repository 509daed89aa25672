"""Relays each IPOPT iteration to a Python callback and lets it cancel the solve.

CasADi calls `iteration_callback` once per IPOPT iteration, after IPOPT has logged it; the
solver's `stats()` already hold that iteration's objective, infeasibilities, barrier parameter
and step, so the report carries IPOPT's own numbers rather than recomputed ones. What then
happens to a report (log, callback, cancel) is the shared
`codesign.solvers.monitor.IterationMonitor`'s business.
"""

from __future__ import annotations

import casadi as ca

from codesign.ocp.results import IterationReport
from codesign.solvers.monitor import IterationMonitor


class IterationRelay(ca.Callback):
    """A `casadi.Callback` with the nlpsol output signature."""

    def __init__(self, size_x: int, size_g: int) -> None:
        ca.Callback.__init__(self)
        self._size_x, self._size_g = size_x, size_g
        self._solver: ca.Function | None = None
        self.monitor = IterationMonitor()
        self.construct("iteration_relay", {})

    def attach(self, solver: ca.Function) -> None:
        """Give the relay the solver whose statistics it reads."""
        self._solver = solver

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
            return [1 if self.monitor.record(report) else 0]
        return [1 if self.monitor.cancel_requested() else 0]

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
            elapsed=self.monitor.elapsed(),
            solver="ipopt",
        )
