"""Progress reports and cancellation for fatrop, which has neither.

fatrop calls no iteration callback and treats a failed evaluation as a number to step through,
so a solve can neither report nor be stopped the way IPOPT's can. Two small functions of x
placed in the stage NLP (`codesign.solvers.fatrop.stage_nlp`) stand in:

- the *probe* takes x and returns 0; it sits in the Lagrangian Hessian, which fatrop evaluates
  once per iteration, so each call is one iteration: it records the objective and the worst bound
  or constraint violation at x (fatrop's dual infeasibility, barrier parameter and step are not
  exposed, so those report NaN), forwards the report and checks for a cancel request;
- the *gate* returns 0 until a cancel (or a failing report callback), then 1; it is added to the
  gap-identity entries of the constraint Jacobian. fatrop's interface insists those entries are
  exactly 1 and raises otherwise, which unwinds the solve at the next Jacobian evaluation. The
  solver wrapper catches that one error and returns the last reported iterate as "cancelled".

Both are compiled C functions calling back into Python (`codesign.solvers.fatrop.probe_hooks`),
so the solver holding them can be saved and loaded (`codesign.solvers.fatrop.saved`); without a
C compiler they are `casadi.Callback`s, same behaviour, and the solver is not saved.

The log, the report callback and the cancel request are the shared
`codesign.solvers.monitor.IterationMonitor`'s, as for IPOPT.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.ocp.results import IterationReport
from codesign.solvers.buffered import BufferedFunction
from codesign.solvers.fatrop.probe_hooks import NativeHooks, active, native_hooks
from codesign.solvers.fatrop.stall import Heartbeat
from codesign.solvers.monitor import IterationMonitor


class _OfX(ca.Callback):
    """A Python callback from the decision vector x to one scalar (the fallback hooks)."""

    def __init__(self, name: str, probe: IterationProbe, size_x: int) -> None:
        ca.Callback.__init__(self)
        self._probe, self._size_x = probe, size_x
        self.construct(name, {})

    def get_n_in(self) -> int:
        return 1

    def get_n_out(self) -> int:
        return 1

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self._size_x)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(1)


class _PythonProbe(_OfX):
    def eval(self, arg: list) -> list[float]:
        self._probe.observe(np.asarray(arg[0], dtype=float).ravel())
        return [0.0]


class _PythonGate(_OfX):
    def eval(self, arg: list) -> list[float]:
        return [self._probe.gate_value()]


class IterationProbe:
    """x -> 0, once per fatrop iteration: records, reports and checks for cancel."""

    def __init__(self, size_x: int, *, native: bool = True) -> None:
        self._progress: BufferedFunction | None = None
        self._armed = False
        self._objective_scale = 1.0
        self.monitor = IterationMonitor()
        self.last_x: npt.NDArray[np.float64] | None = None
        """The latest iterate reported (a cancelled solve returns it)."""
        self.heartbeat = Heartbeat()
        """When the running solve last iterated (`codesign.solvers.fatrop.stall`)."""
        self.hooks: NativeHooks | None = native_hooks(size_x) if native else None
        """The compiled probe and gate; None when they are Python callbacks."""
        if self.hooks is None:
            self._callbacks = (
                _PythonProbe("iteration_probe", self, size_x),
                _PythonGate("cancel_gate", self, size_x),
            )

    @property
    def native(self) -> bool:
        """Whether the probe and gate are compiled (the solver can then be saved)."""
        return self.hooks is not None

    def __call__(self, x: ca.MX) -> ca.MX:
        """The probe as an expression of x (0)."""
        return self.hooks.probe(x) if self.hooks is not None else self._callbacks[0](x)

    def gate(self, x: ca.MX) -> ca.MX:
        """The cancel gate as an expression of x (see the module docstring)."""
        return self.hooks.gate(x) if self.hooks is not None else self._callbacks[1](x)

    def attach(self, x: ca.MX, p: ca.MX, objective: ca.MX, constraints: ca.MX) -> None:
        """The NLP's objective and constraints as expressions of its symbols (x, p).

        One graph for both: the stage functions are evaluated once per report, not twice.
        """
        rows = constraints.numel()
        lbx, ubx = ca.MX.sym("lbx", x.numel()), ca.MX.sym("ubx", x.numel())
        lbg, ubg = ca.MX.sym("lbg", rows), ca.MX.sym("ubg", rows)
        g = constraints
        worst = ca.mmax(ca.vertcat(lbx - x, x - ubx, lbg - g, g - ubg, 0))
        # One call returning two scalars: no large vectors cross into Python per iteration, and
        # on held buffers: converting x and the five fixed inputs to DM cost 4x the evaluation.
        progress = ca.Function("progress", [x, p, lbx, ubx, lbg, ubg], [objective, worst])
        self._progress = BufferedFunction(progress)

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
        if self._progress is not None:
            for index, values in enumerate((parameters, *bounds), start=1):
                self._progress.bind(index, values)  # x, the first input, comes per report
            self._armed = True
        self.last_x = None
        self.heartbeat.restart()

    @contextmanager
    def listening(self) -> Iterator[None]:
        """The compiled probe and gate of this thread report to this probe inside the block."""
        with active(self):
            yield

    # -- what the probe and the gate call -------------------------------------------------------

    def observe(self, x: npt.NDArray[np.float64]) -> None:
        """One iteration at x: record and report it, unless the solve is stopping."""
        self.heartbeat.beat()
        if self.monitor.stopping:
            return
        self.last_x = x
        self.monitor.record(self._report(x))  # a stop shows through the gate

    def gate_value(self) -> float:
        """1 once the solve must stop, else 0."""
        return 1.0 if self.monitor.stopping else 0.0

    def interrupted(self, error: BaseException) -> None:
        """An exception (e.g. a second Ctrl-C) inside a compiled hook: stop, and re-raise later."""
        if self.monitor.callback_error is None:
            self.monitor.callback_error = error

    def _report(self, x: npt.NDArray[np.float64]) -> IterationReport:
        objective, violation = float("nan"), float("nan")
        if self._progress is not None and self._armed:
            f, worst = self._progress(x)
            objective, violation = float(f[0]) / self._objective_scale, float(worst[0])
        return IterationReport(
            iteration=len(self.monitor.reports),
            objective=objective,
            primal_infeasibility=violation,
            dual_infeasibility=float("nan"),
            barrier_parameter=float("nan"),
            step_size=float("nan"),
            elapsed=self.monitor.elapsed(),
            solver="fatrop",
        )
