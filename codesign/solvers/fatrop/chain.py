"""A stage chain (`codesign.solvers.fatrop.layout`) solved by fatrop: what the co-design chain
(`codesign.solvers.fatrop.builder`) and the fixed-design chain (`codesign.solvers.fatrop.fixed`)
share.

fatrop is an interior-point solver with IPOPT's algorithm (filter line search, inertia
correction) whose linear algebra is a Riccati recursion over the stages instead of a general
sparse factorisation. On the chain of N_t N_p stages its step costs time linear in N_t, and the
stage functions are compiled to C (`codesign.solvers.native`). Everything that varies between
solves of one shape is in the parameter vector, so the solver is compiled once per shape and
process. The solve loop is `codesign.solvers.template`; this module maps the problem's
description onto the stage chain and reads fatrop's statistics (`StageChain`).
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.model.actuation import ActuatorParameters
from codesign.ocp.assembly import TaskArrays
from codesign.ocp.evaluation import motor_torques_for
from codesign.ocp.transcription import (
    LIMIT_ROWS_LOWER,
    LIMIT_ROWS_PER_JOINT,
    LIMIT_ROWS_UPPER,
)
from codesign.solvers.buffered import BufferedFunction
from codesign.solvers.description import ProblemDescription
from codesign.solvers.fatrop import saved
from codesign.solvers.fatrop.layout import StageLayout
from codesign.solvers.fatrop.probe import IterationProbe
from codesign.solvers.fatrop.regularity import CHECKED_FUNCTIONS, StartCheck
from codesign.solvers.fatrop.slots import ChainSlots, chain_slots
from codesign.solvers.fatrop.stage_nlp import StageKinds, StageNlp
from codesign.solvers.fatrop.stall import guarded_call
from codesign.solvers.native import compiled_library, needs_compiling
from codesign.solvers.status import SolverOutcome, fatrop_outcome
from codesign.solvers.template import (
    CompiledSolver,
    NumericProblem,
    SolverRun,
    SolveTemplate,
    StartFailure,
)

CACHE_SIZE = 4
STAGE_LIBRARY = "codesign_stages"
"""Name stem of the compiled stage-function libraries in the cache directory."""
MAX_START_GRADIENT = 100.0
"""IPOPT's nlp_scaling_max_gradient: the largest objective gradient entry allowed at the start."""
MOTION_SCALE_FACTOR = 2.0
"""Speeds and accelerations are scaled per joint by this times the median over the tasks of the
guesses' peaks, the same for every task (`motion_scales`)."""

ASSEMBLY_SOURCES = tuple(
    Path(__file__).with_name(name)
    for name in (
        "chain.py",
        "builder.py",
        "layout.py",
        "stage_nlp.py",
        "probe.py",
        "probe_hooks.py",
    )
)
"""The modules whose code shapes a built solver: a saved one is keyed on their source."""

Vector = npt.NDArray[np.float64]


@dataclass(slots=True, kw_only=True)
class CompiledChain(CompiledSolver):
    """One compiled chain shape: the solver and what its solves need besides."""

    gradient: BufferedFunction
    """nlpsol's objective gradient, for the objective scale."""
    start_check: StartCheck
    """nlpsol's ready-made functions (nlp_f, nlp_g, ...) at the start point."""
    nlp: StageNlp
    probe: IterationProbe


def motion_scales(description: ProblemDescription) -> tuple[Vector, Vector]:
    """Per-joint scales of speeds and accelerations, rad/s and rad/s^2, shape (nv,) each.

    Alike for every task, not each task's own peaks (as IPOPT's layout takes them): a joint that
    hardly moves in one task's trapezoid got a tiny scale, and fatrop's one regularisation for
    every variable then moved it in small steps only (docs/decisions.md, "Motion scales shared
    by all tasks", with the iteration counts of each choice).
    """
    v = np.median([task.v_scale for task in description.tasks], axis=0)
    a = np.median([task.a_scale for task in description.tasks], axis=0)
    return MOTION_SCALE_FACTOR * v, MOTION_SCALE_FACTOR * a


SECONDS_PER_FACTOR_UNIT = 7e-9
"""One fatrop iteration's rough time per stage x (states + controls)^3, s: 0.2 s an iteration
on arm6 at 20 tasks (360 stages, width 43) and on arm3 at 200 (3,600 stages, width 22)."""


def expected_iteration(layout: StageLayout) -> float:
    """A rough time of one fatrop iteration on `layout`, s (its Riccati factorisation's cost),
    for telling a slow iteration from a stalled one (`codesign.solvers.fatrop.stall`)."""
    width = layout.nx + layout.steps * layout.nv
    return SECONDS_PER_FACTOR_UNIT * layout.stages * width**3


class StageChain(SolveTemplate[CompiledChain]):
    """A stage chain solved by fatrop: what the co-design and the fixed-design chains share.

    Subclasses give the stage functions, the parameter vector and what the state carries
    after T (`StageLayout.carried`): its start, scale and bounds.
    """

    layout: StageLayout
    sources: ClassVar[tuple[Path, ...]] = ASSEMBLY_SOURCES
    """The modules whose code shapes a built solver (its saved file is keyed on them)."""

    # -- what a chain defines -------------------------------------------------------------------

    @abstractmethod
    def stage_kinds(self) -> StageKinds:
        """The stage functions this layout needs, before compilation."""

    @abstractmethod
    def parameters(
        self,
        nlp: StageNlp,
        description: ProblemDescription,
        scale: Vector,
        objective_scale: float = 1.0,
    ) -> Vector:
        """The parameter vector p of one solve."""

    @abstractmethod
    def start_carried(
        self, x0: Vector, scale: Vector, description: ProblemDescription, task: int
    ) -> None:
        """Fill one task's carried entries of x0 and their scales."""

    @abstractmethod
    def bound_carried(self, lower: Vector, upper: Vector, description: ProblemDescription) -> None:
        """Bound the carried entries (and tighten anything else the chain needs)."""

    @property
    def slots(self) -> ChainSlots:
        """The layout's index sets per task (worked out once per layout)."""
        return chain_slots(self.layout)

    def needs_compiling(self) -> bool:
        """Whether the next solve will compile C code (seconds; once per robot and machine)."""
        if self.is_built():
            return False
        return needs_compiling(self.stage_kinds().functions(), STAGE_LIBRARY)

    def is_built(self) -> bool:
        """Whether this process holds the solver of this problem size already."""
        return self.cache_key() in self.cache

    def compile(self) -> CompiledChain:
        kinds = self.stage_kinds()
        native, library = compiled_library(kinds.functions(), STAGE_LIBRARY)
        kinds = kinds.with_functions(native)
        nlp = StageNlp(self.layout, kinds, self.setup.solver.evaluation_threads)
        # Compiled hooks only serve saving, which needs compiled stage functions too.
        probe = IterationProbe(self.layout.size, native=library is not None)
        probe.heartbeat.expected_iteration = expected_iteration(self.layout)
        solver = self._solver(nlp, probe, library)
        functions = {name: solver.get_function(name) for name in CHECKED_FUNCTIONS}
        x, p = ca.MX.sym("x", self.layout.size), ca.MX.sym("p", nlp.parameter_count)
        probe.attach(x, p, *nlp.objective_and_constraints(x, p))
        lbg, ubg = self._row_bounds()
        return CompiledChain(
            solver=solver,
            monitor=probe.monitor,
            lbg=lbg,
            ubg=ubg,
            gradient=BufferedFunction(functions["nlp_grad_f"]),
            start_check=StartCheck(functions, self.layout),
            nlp=nlp,
            probe=probe,
        )

    def _solver(self, nlp: StageNlp, probe: IterationProbe, library: Path | None) -> ca.Function:
        """The fatrop solver of this shape: loaded when saved before, else built (and saved)."""
        options: dict[str, object] = {
            **self.layout.fatrop_structure(),
            "fatrop": self.setup.solver.fatrop_options(),
            "print_time": False,
            "error_on_fail": False,
            # The multipliers of p and the bound-multiplier post-processing would need
            # derivatives of the oracle itself, which the compiled stage functions do not have.
            "calc_lam_p": False,
            "calc_lam_x": False,
        }
        # Only an all-C solver can be saved (`saved`): its libraries are named by content.
        key = None
        if probe.hooks is not None and library is not None:
            parts = [library, probe.hooks.library, self.layout, self.setup.solver, options]
            key = saved.solver_key(parts, self.sources)
            solver = saved.load(key)
            if solver is not None:
                return solver
        problem, functions = nlp.functions(probe)
        solver = ca.nlpsol("codesign_stages", "fatrop", problem, {"cache": functions, **options})
        if key is not None:
            saved.save(key, solver)
        return solver

    def _row_bounds(self) -> tuple[Vector, Vector]:
        """Gap rows are equalities; limit rows as LIMIT_ROWS_*; inner-node bounds in [-1, 1]."""
        lay, n = self.layout, self.robot.nv
        lower, upper = np.zeros(lay.rows), np.zeros(lay.rows)
        for steps in set(lay.segments):
            stages = lay.interval_stages(steps)
            path = lay.row_indices(stages, lay.nx + lay.path_rows(steps))[lay.nx :]
            limit_rows = LIMIT_ROWS_PER_JOINT * n * steps
            lower[path[:limit_rows]] = np.tile(LIMIT_ROWS_LOWER, n * steps)[:, None]
            upper[path[:limit_rows]] = np.tile(LIMIT_ROWS_UPPER, n * steps)[:, None]
            lower[path[limit_rows:]], upper[path[limit_rows:]] = -1.0, 1.0
        return lower, upper

    # -- the description on the stage chain -----------------------------------------------------

    def numeric_problem(
        self, compiled: CompiledChain, description: ProblemDescription
    ) -> NumericProblem:
        x0, scale = self.start_point(description)
        lbx, ubx = self.variable_bounds(description)
        parameters = self.parameters(compiled.nlp, description, scale)
        # IPOPT's rule (largest start gradient entry at most 100), which fatrop lacks, applied
        # through the task weights; objectives are reported unscaled (docs/decisions.md,
        # "fatrop gets IPOPT's objective scaling").
        gradient = compiled.gradient(x0 / scale, parameters)[0]  # its nonzeros
        largest = np.abs(gradient).max(initial=0.0)
        objective_scale = min(1.0, MAX_START_GRADIENT / max(largest, 1e-300))
        if objective_scale < 1.0:
            parameters = self.parameters(compiled.nlp, description, scale, objective_scale)
        return NumericProblem(
            x0=x0 / scale,
            lbx=lbx / scale,
            ubx=ubx / scale,
            scale=scale,
            parameters=parameters,
            objective_scale=objective_scale,
        )

    def start_point(self, description: ProblemDescription) -> tuple[Vector, Vector]:
        """x0 and the per-variable scales (scaled variables of order one), unscaled."""
        lay, slots = self.layout, self.slots
        x0, scale = np.zeros(lay.size), np.ones(lay.size)
        nodes = slots.stage_nodes
        v_scale, a_scale = motion_scales(description)
        for i, task in enumerate(description.tasks):
            q, v, a, _, duration = task.guess
            at = slots.tasks[i]
            x0[at.q], x0[at.v], x0[at.a] = q[nodes], v[nodes], a
            x0[at.duration] = duration
            scale[at.v], scale[at.a] = v_scale, a_scale
            scale[at.duration] = description.duration_scale
            self.start_carried(x0, scale, description, i)
            if i > 0:
                previous = slots.tasks[i - 1].next_duration
                x0[previous] = duration
                scale[previous] = description.duration_scale
        return x0, scale

    def variable_bounds(self, description: ProblemDescription) -> tuple[Vector, Vector]:
        """Joint limits at stage nodes; T bounded once (its copies are chained), the carried
        block as the chain says."""
        lay, slots = self.layout, self.slots
        lower, upper = np.full(lay.size, -np.inf), np.full(lay.size, np.inf)
        low_t, high_t = description.duration_bounds
        nodes = slots.stage_nodes
        for i, task in enumerate(description.tasks):
            at = slots.tasks[i]
            lower[at.q], upper[at.q] = task.q_lower[nodes], task.q_upper[nodes]
            lower[at.v], upper[at.v] = task.v_lower[nodes], task.v_upper[nodes]
            if i == 0:
                lower[at.duration[0]], upper[at.duration[0]] = low_t, high_t
            else:
                # The jump from the previous task fixes the start; a bound too would repeat it.
                for first in (at.q[0], at.v[0]):
                    lower[first], upper[first] = -np.inf, np.inf
                nxt = slots.tasks[i - 1].next_duration
                lower[nxt], upper[nxt] = low_t, high_t
        self.bound_carried(lower, upper, description)
        return lower, upper

    # -- the solver call ------------------------------------------------------------------------

    def check_start(self, compiled: CompiledChain, numeric: NumericProblem) -> str | None:
        # fatrop steps through a NaN for ever, without calling back (see `regularity`).
        return compiled.start_check(numeric.x0, numeric.parameters)

    def call(
        self, compiled: CompiledChain, numeric: NumericProblem, inputs: dict[str, ca.DM]
    ) -> dict[str, Any]:
        """fatrop's call on a thread of its own, left behind if it stops iterating
        (`codesign.solvers.fatrop.stall`): the solve then fails over to IPOPT."""
        probe = compiled.probe
        bounds = (numeric.lbx, numeric.ubx, compiled.lbg, compiled.ubg)
        probe.arm(numeric.parameters, numeric.objective_scale, bounds)

        def run() -> dict[str, Any]:
            with probe.listening():
                return compiled.solver(**inputs)

        return guarded_call(
            run,
            probe.heartbeat,
            lambda: probe.monitor.stopping,
            probe.interrupted,
            # The spinning call holds this solver's memory: later solves build another.
            lambda: self.cache.discard(self.cache_key()),
        )

    def recover(
        self, error: RuntimeError, compiled: CompiledChain, numeric: NumericProblem
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """A cancel unwinds through the gate (the last iterate returns); else a failed result,
        which the caller hands to IPOPT."""
        if isinstance(error, StartFailure):
            return {"x": numeric.x0}, {"error": str(error), "iter_count": 0}
        if compiled.monitor.stopping and compiled.probe.last_x is not None:
            return {"x": compiled.probe.last_x}, {}
        last = str(error).strip().splitlines()[-1:] or ["unknown error"]
        return {"x": numeric.x0}, {"error": last[0][:200], "iter_count": 0}

    def outcome(self, run: SolverRun, numeric: NumericProblem) -> SolverOutcome:
        output = run.output
        objective = float(np.asarray(output["f"]).ravel()[0]) if "f" in output else float("nan")
        return fatrop_outcome(
            run.stats,
            run.seconds,
            log=run.log,
            stopped=run.stopped,
            objective=objective / numeric.objective_scale,
        )

    # -- reading the solution -------------------------------------------------------------------

    def task_arrays(
        self, x: Vector, task: int, actuators: Sequence[ActuatorParameters]
    ) -> TaskArrays:
        """Every node of one task: stage nodes from x, inner nodes by the same Euler steps.

        The motor torques are the inverse dynamics of the motion (Pinocchio), as the NLP's
        eliminated torques are.
        """
        lay, slots = self.layout, self.slots
        at = slots.tasks[task]
        a = x[at.a]
        duration = float(x[at.duration[0]])
        dt = duration / (lay.points - 1)
        q = np.zeros((lay.points, self.robot.nv))
        v = np.zeros_like(q)
        q[slots.stage_nodes], v[slots.stage_nodes] = x[at.q], x[at.v]
        # Every stage's k-th inner node at once, k = 1, 2, ...: each from the node before it.
        for inner in slots.inner_nodes:
            v[inner] = v[inner - 1] + dt * a[inner - 1]
            q[inner] = q[inner - 1] + dt * v[inner]
        tau = motor_torques_for(
            self.robot,
            actuators,
            self.setup.payload_mass,
            q[:-1],
            v[:-1],
            a,
            self.setup.transcription.friction_smoothing,
        )
        return q, v, a.copy(), tau, duration
