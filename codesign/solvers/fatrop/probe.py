"""Progress reports and cancellation for fatrop, which has neither.

fatrop calls no iteration callback and treats a failed evaluation as a number to step through,
so a solve can neither report nor be stopped the way IPOPT's can. Two small `casadi.Callback`s
placed in the stage NLP (`codesign.solvers.fatrop.stage_nlp`) stand in:

- the *probe* takes x and returns 0; it sits in the Lagrangian Hessian, which fatrop evaluates
  once per iteration, so each call is one iteration: it records the objective and the worst bound
  or constraint violation at x (fatrop's dual infeasibility, barrier parameter and step are not
  exposed, so those report NaN), forwards the report and checks for a cancel request;
- the *gate* returns 0 until a cancel (or a failing report callback), then 1; it is added to the
  gap-identity entries of the constraint Jacobian. fatrop's interface insists those entries are
  exactly 1 and raises otherwise, which unwinds the solve at the next Jacobian evaluation. The
  solver wrapper catches that one error and returns the last reported iterate as "cancelled".

The log, the report callback and the cancel request are the shared
`codesign.solvers.monitor.IterationMonitor`'s, as for IPOPT.
"""

from __future__ import annotations

import casadi as ca
import numpy.typing as npt

from codesign.ocp.results import IterationReport
from codesign.solvers.monitor import IterationMonitor


class _OfX(ca.Callback):
    """A callback from the decision vector x to one scalar."""

    def __init__(self, name: str, size_x: int) -> None:
        ca.Callback.__init__(self)
        self._size_x = size_x
        self.construct(name, {})

    def get_n_in(self) -> int:
        return 1

    def get_n_out(self) -> int:
        return 1

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self._size_x)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(1)


class _Gate(_OfX):
    """0 while the solve may go on, 1 once it must stop."""

    def __init__(self, probe: IterationProbe, size_x: int) -> None:
        self._probe = probe
        super().__init__("cancel_gate", size_x)

    def eval(self, arg: list) -> list[float]:
        return [1.0 if self._probe.monitor.stopping else 0.0]


class IterationProbe(_OfX):
    """x -> 0, once per fatrop iteration: records, reports and checks for cancel."""

    def __init__(self, size_x: int) -> None:
        self._progress: ca.Function | None = None
        self._arguments: list[ca.DM] = []
        self._objective_scale = 1.0
        self.monitor = IterationMonitor()
        self.last_x: ca.DM | None = None
        """The latest iterate reported (a cancelled solve returns it)."""
        super().__init__("iteration_probe", size_x)
        self._gate = _Gate(self, size_x)

    def gate(self, x: ca.MX) -> ca.MX:
        """The cancel gate as an expression of x (see the module docstring)."""
        return self._gate(x)

    def attach(self, objective: ca.Function, constraints: ca.Function) -> None:
        """The NLP's objective and constraint functions of (x, p)."""
        x = ca.MX.sym("x", objective.size1_in(0))
        p = ca.MX.sym("p", objective.size1_in(1))
        rows = constraints.size1_out(0)
        lbx, ubx = ca.MX.sym("lbx", x.numel()), ca.MX.sym("ubx", x.numel())
        lbg, ubg = ca.MX.sym("lbg", rows), ca.MX.sym("ubg", rows)
        g = constraints(x, p)
        worst = ca.mmax(ca.vertcat(lbx - x, x - ubx, lbg - g, g - ubg, 0))
        # One call returning two scalars: no large vectors cross into Python per iteration.
        self._progress = ca.Function(
            "progress", [x, p, lbx, ubx, lbg, ubg], [objective(x, p), worst]
        )

    def arm(
        self,
        parameters: npt.ArrayLike,
        objective_scale: float,
        bounds: tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike, npt.ArrayLike],
    ) -> None:
        """This solve's parameters and scaled bounds (lbx, ubx, lbg, ubg), for the reports.

        `objective_scale` is the factor the solver's objective carries; reports divide it out.
        """
        self._objective_scale = objective_scale
        self._arguments = [ca.DM(parameters)] + [ca.DM(b) for b in bounds]
        self.last_x = None

    def eval(self, arg: list) -> list[float]:
        if self.monitor.stopping:
            return [0.0]
        self.last_x = arg[0]
        self.monitor.record(self._report(arg[0]))  # a stop shows through the gate
        return [0.0]

    def _report(self, x: ca.DM) -> IterationReport:
        objective, violation = float("nan"), float("nan")
        if self._progress is not None and self._arguments:
            f, worst = self._progress(x, *self._arguments)
            objective, violation = float(f) / self._objective_scale, float(worst)
        return IterationReport(
            iteration=len(self.monitor.reports),
            objective=objective,
            primal_infeasibility=violation,
            dual_infeasibility=float("nan"),
            barrier_parameter=float("nan"),
            step_size=float("nan"),
            elapsed=self.monitor.elapsed(),
        )
