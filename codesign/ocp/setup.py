"""How a solve is set up: payload, cost weights, transcription and solver options."""

from __future__ import annotations

import dataclasses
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
                    f"CostWeights.{name} must be finite and > 0, got {value}",
                    hint="set a positive number",
                )


WARM_MU_INIT = 1e-3
"""The barrier parameter a warm-started solve starts from (`SolverOptions.for_warm_start`)."""


@dataclass(frozen=True, slots=True)
class SolverOptions:
    """Solver settings (IPOPT and fatrop), written out in one place."""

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
    co-design) two threads were slower (docs/decisions.md, "fatrop evaluations serial")."""
    codesign_solver: str = "fatrop"
    """Solver of the co-design NLP: "fatrop" (the stage chain, `codesign.solvers.fatrop.builder`)
    or "ipopt" (one sparse NLP, `codesign.solvers.ipopt.builder`)."""
    codesign_method: str = "auto"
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
            # Fewer iterations than "adaptive" from a nearly feasible start, without its extra
            # quality-function solves (docs/decisions.md, "IPOPT: monotone barrier").
            "mu_strategy": "monotone",
            "mu_init": self.mu_init,
            # MUMPS' default 1000 % over-allocation page-faults its work space in at every
            # factorisation (docs/decisions.md, "MUMPS work space at 50 %").
            "mumps_mem_percent": 50,
        }
        return options

    def for_warm_start(self) -> SolverOptions:
        """These options for a solve warm-started from a nearby optimum: the barrier starts at
        `WARM_MU_INIT` (at most `mu_init`). A larger one first pushes the start off the limits it
        has to come back to (docs/decisions.md, "Warm solves from a small barrier")."""
        return dataclasses.replace(self, mu_init=min(self.mu_init, WARM_MU_INIT))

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
            # The Hessian is indefinite at most iterates: growing a failed regularisation 2x,
            # not 8x, keeps it near the smallest that works (docs/decisions.md, "kappa_wplus").
            "kappa_wplus": 2.0,
            # Other options measured and not adopted: docs/decisions.md, "fatrop options
            # measured and not adopted".
            # No second-order corrections: fatrop's accepted corrections took it on detours that
            # the next steps undid (docs/decisions.md, "no second-order corrections").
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

    def for_warm_start(self) -> ProblemSetup:
        """This setup for a solve warm-started from a nearby optimum (its solver options
        `SolverOptions.for_warm_start`)."""
        return dataclasses.replace(self, solver=self.solver.for_warm_start())

    def validate(self) -> None:
        """Raise TaskError for a bad weight, transcription setting or payload mass."""
        self.weights.validate()
        self.transcription.validate()
        if not (np.isfinite(self.payload_mass) and self.payload_mass >= 0.0):
            raise TaskError(f"ProblemSetup.payload_mass must be >= 0 kg, got {self.payload_mass}")
