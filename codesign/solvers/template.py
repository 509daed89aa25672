"""The one solve loop of both transcriptions (`SolveTemplate`); each supplies a few hooks.

A solve: describe the problem once (`codesign.solvers.description`); fetch the compiled solver
of this problem shape from the per-process cache (`codesign.solvers.cache`); map the
description onto the transcription's variables (hook); under the compiled solver's lock, point
its iteration monitor (`codesign.solvers.monitor`) at this solve and run the solver, turning a
solver error into a failed result where the transcription can (hook); read the solver's
statistics (hook, through `codesign.solvers.status`); unpack the solution (hooks) and assemble
the result (`codesign.ocp.assembly`).
"""

from __future__ import annotations

import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Hashable, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Generic, TypeVar

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.model.actuation import ActuatorParameters
from codesign.model.design import Design, DesignBounds, ParametricActuation
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.assembly import SolveRecord, TaskArrays, optimised_result
from codesign.ocp.results import IterationReport, SolveResult
from codesign.ocp.setup import CancelCheck, IterationCallback, ProblemSetup
from codesign.solvers.cache import SolverCache, shape_key
from codesign.solvers.description import ProblemDescription, describe
from codesign.solvers.monitor import IterationMonitor
from codesign.solvers.status import SolverOutcome

Vector = npt.NDArray[np.float64]


@dataclass(slots=True, kw_only=True)
class CompiledSolver:
    """One compiled problem shape: the solver, its monitor and its constraint-row bounds."""

    solver: ca.Function
    monitor: IterationMonitor
    lbg: Vector
    ubg: Vector
    lock: threading.Lock = field(default_factory=threading.Lock)
    """One solve at a time per compiled solver (its monitor is per solve)."""
    row_bounds: tuple[ca.DM, ca.DM] = field(init=False)
    """lbg and ubg as DM, converted once (see `_dense`)."""

    def __post_init__(self) -> None:
        self.row_bounds = (_dense(self.lbg), _dense(self.ubg))


@dataclass(frozen=True, slots=True, eq=False)
class NumericProblem:
    """The solver's numeric inputs in scaled variables (x = scale * x_scaled)."""

    x0: Vector
    lbx: Vector
    ubx: Vector
    scale: Vector
    parameters: Vector
    objective_scale: float = 1.0
    """Factor on the whole objective (task weights); results and reports divide it out."""


@dataclass(frozen=True, slots=True, eq=False)
class SolverRun:
    """What one solver call left: its outputs (scaled x, ...), statistics and log."""

    output: dict[str, Any]
    stats: dict[str, Any]
    log: tuple[IterationReport, ...]
    stopped: bool
    """The monitor stopped the solve (cancel requested or the report callback failed)."""
    seconds: float
    """Wall time of the solver call, s."""


class StartFailure(RuntimeError):
    """The start point is unusable (e.g. a NaN in an NLP function); no solver call is made."""


Compiled = TypeVar("Compiled", bound=CompiledSolver)


class SolveTemplate(ABC, Generic[Compiled]):
    """The solve loop; subclasses map the description onto their layout and read their solver."""

    cache: ClassVar[SolverCache[Any]]
    """Compiled solvers of this transcription, by problem shape."""

    def __init__(
        self,
        robot: RobotModel,
        tasks: tuple[TaskSpec, ...],
        setup: ProblemSetup,
        layout: Hashable,
        *,
        actuation: ParametricActuation | None = None,
        bounds: DesignBounds | None = None,
        fixed_actuators: Sequence[ActuatorParameters] | None = None,
    ) -> None:
        self.robot, self.tasks, self.setup, self.layout = robot, tasks, setup, layout
        self.actuation, self.bounds = actuation, bounds
        self.fixed_actuators = list(fixed_actuators or [])

    def solve(
        self,
        guess_actuators: Sequence[ActuatorParameters],
        design_guess: Design | None,
        warm_start: SolveResult | None,
        on_iteration: IterationCallback | None,
        cancel: CancelCheck | None,
    ) -> SolveResult:
        """Solve from the given guess; returns a result whatever the solver's outcome."""
        started = time.perf_counter()
        description = describe(
            self.robot,
            self.tasks,
            self.setup,
            guess_actuators,
            design_guess=design_guess,
            warm_start=warm_start,
            bounds=self.bounds,
            fixed_actuators=self.fixed_actuators,
        )
        compiled = self.compiled_solver()
        numeric = self.numeric_problem(compiled, description)
        run = self._run(compiled, numeric, on_iteration, cancel, started)
        x_opt = np.asarray(run.output["x"], dtype=float).ravel() * numeric.scale
        design, actuators = self._design(self.design_vector(x_opt))
        solution = [self.task_arrays(x_opt, i, actuators) for i in range(len(self.tasks))]
        record = _record(self.outcome(run, numeric), run, time.perf_counter() - started)
        return optimised_result(
            self.robot,
            self.tasks,
            self.setup,
            solution,
            actuators=actuators,
            design=design,
            record=record,
        )

    def compiled_solver(self) -> Compiled:
        """This shape's compiled solver, compiled on first use in the process."""
        return self.cache.get(self.cache_key(), self.compile)

    def cache_key(self) -> tuple:
        """Robot, layout, transcription, solver options and actuation model (not parameters)."""
        return shape_key(self.robot, self.layout, self.setup, self.actuation)

    def _run(
        self,
        compiled: Compiled,
        numeric: NumericProblem,
        on_iteration: IterationCallback | None,
        cancel: CancelCheck | None,
        started: float,
    ) -> SolverRun:
        monitor = compiled.monitor
        with compiled.lock:
            with monitor.muted():
                failure = self.check_start(compiled, numeric)
            monitor.reset(on_iteration, cancel, started)
            solve_started = time.perf_counter()
            try:
                if failure is not None:
                    raise StartFailure(failure)
                lbg, ubg = compiled.row_bounds
                inputs = {
                    "x0": _dense(numeric.x0),
                    "lbx": _dense(numeric.lbx),
                    "ubx": _dense(numeric.ubx),
                    "lbg": lbg,
                    "ubg": ubg,
                    "p": _dense(numeric.parameters),
                }
                output = self.call(compiled, numeric, inputs)
                stats = compiled.solver.stats()
            except RuntimeError as error:
                output, stats = self.recover(error, compiled, numeric)
            seconds = time.perf_counter() - solve_started
            log, error, stopped = monitor.log, monitor.callback_error, monitor.stopping
        if error is not None:
            raise error
        return SolverRun(output, stats, log, stopped, seconds)

    def _design(self, gamma: Vector | None) -> tuple[Design | None, list[ActuatorParameters]]:
        """The design found (clipped into its bounds) and its actuators, or the fixed ones."""
        if self.actuation is None or gamma is None:
            return None, list(self.fixed_actuators)
        design = clipped_design(gamma, self.bounds, self.robot.nv)
        return design, self.actuation.for_design(design)

    # -- hooks ----------------------------------------------------------------------------------

    @abstractmethod
    def compile(self) -> Compiled:
        """Build this shape's solver (called once per shape and process, by the cache)."""

    @abstractmethod
    def numeric_problem(
        self, compiled: Compiled, description: ProblemDescription
    ) -> NumericProblem:
        """The description mapped onto this transcription's variables and parameters."""

    @abstractmethod
    def outcome(self, run: SolverRun, numeric: NumericProblem) -> SolverOutcome:
        """Status, return code, iterations, timings and objective of the solver call."""

    @abstractmethod
    def design_vector(self, x: Vector) -> Vector | None:
        """gamma from an unscaled solution; None when the design was fixed."""

    @abstractmethod
    def task_arrays(
        self, x: Vector, task: int, actuators: Sequence[ActuatorParameters]
    ) -> TaskArrays:
        """One task's (q, v, a, tau_m, T) at every node, from an unscaled solution."""

    def check_start(self, compiled: Compiled, numeric: NumericProblem) -> str | None:
        """Why the start point cannot be solved from, or None (the monitor records nothing)."""
        return None

    def call(
        self, compiled: Compiled, numeric: NumericProblem, inputs: dict[str, ca.DM]
    ) -> dict[str, Any]:
        """The solver call on `inputs` (x0, bounds, p), with anything its callbacks need of
        this solve beyond the monitor's reset."""
        return compiled.solver(**inputs)

    def recover(
        self, error: RuntimeError, compiled: Compiled, numeric: NumericProblem
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """(outputs, stats) standing in for a solver call that raised; by default re-raise."""
        raise error


def _dense(values: Vector) -> ca.DM:
    """A solver input as DM: a numpy argument costs the call about 0.3 ms to convert, twice
    what converting it here does (the same numbers either way)."""
    return ca.DM(values)


def _record(outcome: SolverOutcome, run: SolverRun, wall_time: float) -> SolveRecord:
    return SolveRecord(
        status=outcome.status,
        return_code=outcome.return_code,
        iterations=outcome.iterations,
        wall_time=wall_time,
        solver_time=outcome.solver_time,
        evaluation_time=outcome.evaluation_time,
        objective=outcome.objective,
        log=run.log,
    )


def clipped_design(gamma: Vector, bounds: DesignBounds | None, nv: int) -> Design:
    """The solver's design, clipped into the bounds (solvers may sit a hair outside them)."""
    if bounds is not None:
        gamma = np.clip(gamma, bounds.lower(nv), bounds.upper(nv))
    return Design.from_vector(gamma)
