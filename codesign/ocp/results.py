"""What a solve returns: plain frozen dataclasses in SI units, with a status, never an exception."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np
import numpy.typing as npt

from codesign.model.actuation import ActuatorParameters
from codesign.model.design import Design


class SolveStatus(Enum):
    """How a solve ended."""

    CONVERGED = "converged"
    ACCEPTABLE = "acceptable"
    """The solver (IPOPT or fatrop) stopped at its looser 'acceptable' tolerances."""
    MAX_ITER = "max_iter"
    INFEASIBLE = "infeasible"
    RESTORATION_FAILED = "restoration_failed"
    CANCELLED = "cancelled"
    FAILED = "failed"
    EVALUATED = "evaluated"
    """No solve: a given trajectory was evaluated (the baseline case)."""

    @property
    def usable(self) -> bool:
        """Whether the point is a solution worth ranking and exporting."""
        return self in {SolveStatus.CONVERGED, SolveStatus.ACCEPTABLE, SolveStatus.EVALUATED}


@dataclass(frozen=True, slots=True)
class IterationReport:
    """One solver iteration, as the solver itself logs it (fatrop: NaN where it reports none)."""

    iteration: int
    objective: float
    primal_infeasibility: float
    dual_infeasibility: float
    barrier_parameter: float
    step_size: float
    """Primal step length alpha_pr."""
    elapsed: float
    """Wall time since the solve started, s."""
    solver: str = ""
    """Who made the report: "fatrop", "ipopt" (also a fatrop failure solved again) or
    "decomposed" (an outer iteration, `codesign.solvers.methods.Decomposed`); "" when not known
    (a report read back from a result store written before it kept the solver, version 1)."""


@dataclass(frozen=True, slots=True, eq=False)
class TaskTrajectory:
    """The optimised (or evaluated) motion of one task and what it costs."""

    name: str
    timepts: npt.NDArray[np.float64]
    """Node times, s, shape (N_p,)."""
    q: npt.NDArray[np.float64]
    """Joint positions, rad, shape (N_p, nv)."""
    v: npt.NDArray[np.float64]
    """Joint speeds, rad/s, shape (N_p, nv)."""
    a: npt.NDArray[np.float64]
    """Joint accelerations, rad/s^2, shape (N_p - 1, nv)."""
    tau_m: npt.NDArray[np.float64]
    """Motor torques, N·m, shape (N_p - 1, nv)."""
    motor_speed: npt.NDArray[np.float64]
    """Rotor speed over each interval, n * v_{k+1}, rad/s, shape (N_p - 1, nv)."""
    power: npt.NDArray[np.float64]
    """Electrical power per joint (19), W, shape (N_p - 1, nv)."""
    duration: float
    """Final time T, s."""
    energy: float
    """Integral of sum_j max(P_j, 0), J (exact positive part, not the smoothed one)."""
    position_error: float
    """Distance of the payload from its target at T, m."""
    cost: float
    """energy + w_t T + w_pos |p* - p(T)|^2 (the exact-energy version of (5))."""
    weight: float = 1.0


@dataclass(frozen=True, slots=True, eq=False)
class SolveResult:
    """A co-design, a trajectory optimisation with the design fixed, or a baseline evaluation."""

    status: SolveStatus
    return_code: str
    """The solver's return status (IPOPT's string; fatrop's flag as "fatrop: <IPOPT's name>")."""
    iterations: int
    wall_time: float
    """Whole solve including NLP construction, s."""
    solver_time: float
    """Time inside the solver excluding function evaluations, s."""
    evaluation_time: float
    """Time spent in NLP function/derivative evaluations, s."""
    design: Design | None
    """The continuous design (None when the actuators were discrete catalogue parts)."""
    actuators: tuple[ActuatorParameters, ...]
    """Numeric actuator parameters per joint used in (or found by) the solve."""
    tasks: tuple[TaskTrajectory, ...]
    objective: float
    """The solver's objective (smoothed energy plus terminal costs, unscaled)."""
    max_dynamics_residual: float
    """Worst |N tau_m - (RNEA + N^2 I a + N tau_f)|, recomputed with pin.rnea, N·m."""
    max_constraint_violation: float
    """Worst violation of the actuator limits, kinematic defects and bounds, recomputed."""
    power_smoothing: float
    """tanh width of the positive-part smoothing used, W."""
    iteration_log: tuple[IterationReport, ...] = ()
    warnings: tuple[str, ...] = ()

    @property
    def converged(self) -> bool:
        """Whether IPOPT reported success (to full or acceptable tolerance)."""
        return self.status in {SolveStatus.CONVERGED, SolveStatus.ACCEPTABLE}

    @property
    def total_cost(self) -> float:
        """Weighted sum of the task costs."""
        return float(sum(task.weight * task.cost for task in self.tasks))

    @property
    def mean_energy(self) -> float:
        """Mean task energy, J."""
        return float(np.mean([task.energy for task in self.tasks]))

    @property
    def mean_duration(self) -> float:
        """Mean task duration, s."""
        return float(np.mean([task.duration for task in self.tasks]))

    @property
    def mean_cost(self) -> float:
        """Mean task cost."""
        return float(np.mean([task.cost for task in self.tasks]))
