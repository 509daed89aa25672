"""How a solve is set up: payload, cost weights, transcription and solver options."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from codesign.errors import TaskError
from codesign.ocp.results import IterationReport
from codesign.ocp.transcription import Transcription

IterationCallback = Callable[[IterationReport], None]
CancelCheck = Callable[[], bool]


@dataclass(frozen=True, slots=True)
class CostWeights:
    """Weights of the terminal cost (10): w_t T + w_pos |p* - p(T)|^2."""

    w_t: float = 10.0
    """Per second of task duration."""
    w_pos: float = 1.0e6
    """Per square metre of final payload position error."""

    def validate(self) -> None:
        """Raise TaskError for a NaN, infinite or non-positive weight."""
        for name in ("w_t", "w_pos"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise TaskError(
                    f"weights.{name} must be finite and > 0, got {value}",
                    hint="set a positive number",
                )


@dataclass(frozen=True, slots=True)
class SolverOptions:
    """IPOPT settings, written out in one place."""

    max_iter: int = 3000
    tol: float = 1e-6
    acceptable_tol: float = 1e-4
    linear_solver: str = "mumps"
    print_level: int = 0
    mu_init: float = 1e-2
    """Initial barrier parameter; small because the initial guess is already feasible-ish."""
    expand: bool = True
    """Expand to SX and form exact derivatives once (`codesign.solvers.ipopt.derivatives`)."""
    decompose_tasks: bool = True
    """Solve fixed-design trajectory optimisations task by task (they are independent)."""
    lift_shared: bool = True
    """Per-interval copies of T and gamma (see `NlpLayout.lifted`)."""
    stage_intervals: int = 2
    """Collocation intervals per fatrop stage (`codesign.solvers.fatrop.layout`)."""
    evaluation_threads: int = 1
    """Threads that evaluate fatrop's stage functions (each NLP function maps its stage function
    over the stages in this many chunks, `codesign.solvers.fatrop.stage_nlp`); 1 = serial.
    Serial by default: with the second core busy (a run's pool solves Table I's cases beside the
    co-design) two threads were slower, 30.4 s against 25.5 s at 50 tasks
    (`bench/bench_codesign.py --tasks 50 --threads 1|2`, 2-core machine, load ~2)."""
    codesign_solver: str = "fatrop"
    """Solver of the co-design NLP: "fatrop" (the stage chain, `codesign.solvers.fatrop.builder`)
    or "ipopt" (one sparse NLP, `codesign.solvers.ipopt.builder`)."""
    codesign_method: str = "monolithic"
    """How the co-design is solved (`codesign.solvers.methods`): "monolithic" (one NLP over all
    tasks on `codesign_solver`), "decomposed" (a trust-region step on the design over per-task
    solves, in parallel) or "auto" (`codesign.solvers.methods.AUTO_RULE`)."""
    fixed_design_solver: str = "fatrop"
    """Solver of the trajectory optimisations with the actuators fixed (Table I case 2,
    selection, the finer-grid check): "fatrop" (the stage chain without the design,
    `codesign.solvers.fatrop.fixed`) or "ipopt" (`NlpBuilder` with `fixed_actuators`)."""

    def ipopt_options(self) -> dict[str, object]:
        """The `ipopt.*` dictionary handed to `casadi.nlpsol`."""
        options: dict[str, object] = {
            "max_iter": self.max_iter,
            "tol": self.tol,
            "acceptable_tol": self.acceptable_tol,
            "linear_solver": self.linear_solver,
            "print_level": self.print_level,
            "sb": "yes",
            # Measured on arm3 (bench/bench_codesign.py): the monotone barrier from a small
            # mu_init needs fewer iterations than "adaptive" here, and skips the adaptive
            # strategy's extra quality-function solves (a third of IPOPT's time at 10 tasks).
            "mu_strategy": "monotone",
            "mu_init": self.mu_init,
            # MUMPS' default over-allocation (1000 %) made every factorization page-fault its
            # work space in again: 3 s of system time in 20 s at 20 tasks; 50 % removes it.
            "mumps_mem_percent": 50,
        }
        return options

    def fatrop_options(self) -> dict[str, object]:
        """The `fatrop.*` dictionary: the same tolerances, limit and barrier start as IPOPT's."""
        return {
            "max_iter": self.max_iter,
            "tol": self.tol,
            # IPOPT's "acceptable" termination, with IPOPT's default of 15 iterations in a row.
            "tol_acceptable": self.acceptable_tol,
            "acceptable_iter": 15,
            "mu_init": self.mu_init,
            "print_level": self.print_level,
            # The co-design's Hessian is indefinite at most iterates, so every step needs an
            # inertia correction. Growing a failed regularisation 2x instead of 8x keeps it near
            # the smallest that works; measured on arm3, 50 tasks: 446 -> 334 iterations.
            "kappa_wplus": 2.0,
            # Measured and not adopted (arm3, paper session, with `motion_scales`; iterations at
            # 50 tasks conservative / efficiency, now 194 / 234): kappa_wmin 0.1 (each step
            # first tries the last regularisation shrunk 10x, not 3x) 187 / 225 and seeds 1-3
            # 216, 230, 216 / 248, 254, 306 -> 184, 221, 181 / 213, 234, 251, but 20 tasks
            # 125 / 188 -> 150 / 195 and 5 tasks 70 / 71 -> 75 / 86, with ~1.5 more
            # factorizations per iteration (0.2: 220 / 221, 0.05: 208 / 239); mu_init 0.1
            # 221 / 230, 1e-3 201 / 265; barrier_tol_factor 30: 202 / 237; kappa_wplus 4:
            # 280 / 250; bound_push = bound_frac = 0.1: 198 / 236; lam_max 0: 219 / 228;
            # watchdog_shortened_iter_trigger 0 or 5: 194 / 234, 194 / 242; the objective
            # scaled 0.3x or 3x: 234 / 265, 217 / 253; T's scale 0.5x 200 / 234; gamma's 0.5x
            # or 2x 213 / 277, 221 / 236. tol 1e-5 would save 3 / 0: the last ~36 iterations
            # (the objective is within 1e-4 of the final one after 157 / 198) go to the last
            # barrier values, not to the stop rule.
            # No second-order corrections. fatrop's accepted corrections (flags F, H in its
            # log) moved to iterates with a higher objective and about twice the dual
            # infeasibility; the next steps undid them. With the load-dependent gear loss
            # (friction model `efficiency`: no Coulomb term, so the motors regenerate and the
            # smoothed positive part of power is crossed far more often) 246 of 656 iterations
            # were such steps on 5 tasks. Measured on arm3, paper session (N_p 35), iterations
            # with -> without: efficiency 5 tasks 654 -> 77, 20 tasks 295 -> 179, 50 tasks
            # 1204 -> 337; conservative 203 -> 83, 219 -> 191, 333 -> 257; same optima.
            "max_soc": 0,
        }


@dataclass(frozen=True, slots=True)
class ProblemSetup:
    """Everything a solve needs besides the robot, the tasks and the actuators."""

    payload_mass: float = 0.25
    """kg."""
    weights: CostWeights = field(default_factory=CostWeights)
    transcription: Transcription = field(default_factory=Transcription)
    solver: SolverOptions = field(default_factory=SolverOptions)

    def validate(self) -> None:
        """Raise TaskError for a bad weight, transcription setting or payload mass."""
        self.weights.validate()
        self.transcription.validate()
        if not (np.isfinite(self.payload_mass) and self.payload_mass >= 0.0):
            raise TaskError(f"ProblemSetup.payload_mass must be >= 0 kg, got {self.payload_mass}")
