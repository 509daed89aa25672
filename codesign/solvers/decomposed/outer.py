"""The decomposed co-design: a bounded trust-region Newton method on the shared design gamma
over V(gamma) = sum_i V_i(gamma), the tasks' optimal costs (METHOD.md, "Solving it").

Per outer iteration every task is solved at the trial gamma (`codesign.solvers.decomposed.inner`,
on the backend of `codesign.solvers.decomposed.shares`) and returns V_i with its exact gradient
and Hessian; the step is the trust-region subproblem's (`box_qp`) in variables scaled by the
current |gamma| (so the region bounds the relative change of each mass and ratio).

- A trial where any task's inner solve is not usable (failed, infeasible, iteration limit) is
  rejected like a trial that raised V: the region shrinks and the warm starts stay at the last
  accepted design ("shrink the step"; no elastic formulation).
- Converged when the projected gradient (scaled) is within `tolerance` (1 + |V|), when the
  quadratic model's best step over the whole box (a Newton decrement, not bounded by the
  trust region) promises less than `model_tolerance` (1 + |V|), or when steps too small for
  the inner solves to resolve fail twice in a row.
- A cancel stops within one round of inner solves (they see the cancel too) and returns the
  last accepted design with its trajectories, marked cancelled.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from codesign.model.design import Design
from codesign.ocp.assembly import combine_task_results
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import IterationReport, SolveResult, SolveStatus
from codesign.solvers.decomposed.box_qp import model_value, solve_box_qp
from codesign.solvers.decomposed.inner import TaskOutcome
from codesign.solvers.decomposed.shares import Shares

Vector = npt.NDArray[np.float64]

ACCEPT_RATIO = 1e-4
"""A trial is accepted when V fell by at least this share of the decrease the model promised."""
STRONGER_STEPS = (0.5, 1.0)
"""How far towards the strongest design the start moves, in turn, when a task cannot be
solved at the initial one (`OuterStep._stronger_starts`)."""


def _weak_start(
    problem: CodesignProblem, failed: list[TaskOutcome], weak: Vector, stronger: Vector
) -> str:
    """The warning that the co-design started from a stronger design than asked."""
    names = ", ".join(problem.tasks[o.index].name for o in failed[:3])
    more = f" and {len(failed) - 3} more" if len(failed) > 3 else ""
    before, after = Design.from_vector(weak), Design.from_vector(stronger)
    return (
        f"{names}{more}: no usable solution at the initial design (motor mass up to "
        f"{before.motor_mass.max():.2g} kg, ratio up to {before.gear_ratio.max():.3g}); the "
        f"co-design started from a stronger one (up to {after.motor_mass.max():.2g} kg, "
        f"{after.gear_ratio.max():.3g})"
    )


@dataclass(frozen=True, slots=True)
class OuterSettings:
    """The outer trust-region method's settings."""

    max_iterations: int = 60
    tolerance: float = 1e-6
    """Projected-gradient stop, relative to 1 + |V| (see the module)."""
    noise: float = 1e-9
    """A predicted decrease below noise (1 + |V|) ends the iterations (nothing left to gain)."""
    model_tolerance: float = 1e-6
    """Converged when the quadratic model's best step over the box (up to `max_radius`)
    promises less than model_tolerance (1 + |V|): what the inner solves resolve
    (`resolution`), so no step left could show in V (docs/decisions.md: 1e-5 failed the
    full-problem KKT test; 1e-7 spent three more rounds at 50 tasks for 2e-5 of V)."""
    resolution: float = 1e-6
    """Two rejected steps in a row that promised less than resolution (1 + |V|) end them too:
    the inner solves (tolerance 1e-6) resolve V no finer than that."""
    initial_radius: float = 0.3
    """First trust region: each gamma entry may change by this fraction of itself."""
    max_radius: float = 2.0
    min_radius: float = 1e-8


@dataclass(slots=True)
class _Point:
    """An accepted design with its tasks' outcomes and their sums."""

    gamma: Vector
    outcomes: list[TaskOutcome]
    value: float
    gradient: Vector
    hessian: Vector


def _shrink(point: _Point, trial: _Point | None, step: Vector) -> float:
    """The share of a rejected step the next region allows: the minimum of the quadratic
    through V(0), V'(0) along the step and V(1) (Conn, Gould and Toint, sec. 17.1), kept in
    [0.1, 0.5]; 0.25 when the trial failed."""
    if trial is None:
        return 0.25
    slope = float(point.gradient @ step)
    rise = trial.value - point.value - slope
    if slope >= 0 or rise <= 0:
        return 0.25
    return float(np.clip(-slope / (2.0 * rise), 0.1, 0.5))


class OuterStep:
    """Runs the trust-region iterations of one decomposed co-design."""

    def __init__(
        self,
        problem: CodesignProblem,
        shares: Shares,
        settings: OuterSettings,
        on_iteration: Callable[[IterationReport], None] | None,
        cancel: Callable[[], bool] | None,
        on_tasks: Callable[[int, int], None] | None = None,
    ) -> None:
        self.problem, self.shares, self.settings = problem, shares, settings
        self.on_iteration, self.cancel, self.on_tasks = on_iteration, cancel, on_tasks
        nv = problem.robot.nv
        self.lower, self.upper = problem.bounds.lower(nv), problem.bounds.upper(nv)
        self.log: list[IterationReport] = []
        self.inner_iterations = 0
        self.rejected_failures = 0
        self.latest: list[TaskOutcome] = []
        self.start_warnings: list[str] = []
        self.started = time.perf_counter()

    def run(self, gamma: Vector) -> SolveResult:
        """The co-design from `gamma` (clipped into the bounds)."""
        gamma = np.clip(np.asarray(gamma, dtype=float), self.lower, self.upper)
        self.start = gamma
        point, failed = self._evaluate(gamma)
        for stronger in self._stronger_starts(gamma):
            if point is not None or self._cancelled():
                break
            self.start_warnings.append(_weak_start(self.problem, failed, gamma, stronger))
            # The tasks solved at the weaker design start warm from there (and keep the IK
            # branch they chose): only those that failed are solved cold again.
            self.shares.commit()
            point, failed = self._evaluate(stronger)
        if point is None:
            return self._first_failed(failed)
        self.shares.commit()
        radius, status, reason = self.settings.initial_radius, SolveStatus.MAX_ITER, ""
        rejected_small, just_rejected = 0, False
        self._report(0, point, radius)
        for iteration in range(1, self.settings.max_iterations + 1):
            scale = np.maximum(np.abs(point.gamma), 1e-3)
            done = self._converged(point, scale)
            if done:
                status, reason = SolveStatus.CONVERGED, done
                break
            if self._cancelled():
                status, reason = SolveStatus.CANCELLED, "cancelled"
                break
            left = self._step(point, scale, self.settings.max_radius)[1]
            if left <= self.settings.model_tolerance * (1.0 + abs(point.value)):
                status = SolveStatus.CONVERGED
                reason = f"the model promises at most {left:.1e} more decrease"
                break
            step, predicted = self._step(point, scale, radius)
            if predicted <= self.settings.noise * (1.0 + abs(point.value)):
                status, reason = SolveStatus.CONVERGED, "no decrease left above the inner noise"
                break
            trial, failed = self._evaluate(point.gamma + step)
            if self._cancelled():
                status, reason = SolveStatus.CANCELLED, "cancelled"
                break
            ratio = -np.inf if trial is None else (point.value - trial.value) / predicted
            small = predicted <= self.settings.resolution * (1.0 + abs(point.value))
            rejected_small = rejected_small + 1 if ratio <= ACCEPT_RATIO and small else 0
            if rejected_small >= 2:
                status, reason = self._stalled(
                    trial, "steps below the inner solves' resolution no longer decrease V"
                )
                break
            length = float(np.max(np.abs(step) / scale))
            if trial is not None and ratio > ACCEPT_RATIO:
                self.shares.commit()
                expand = ratio > 0.75 and length > 0.99 * radius and not just_rejected
                point, just_rejected = trial, False
                if expand:
                    radius = min(2.0 * radius, self.settings.max_radius)
                elif ratio < 0.25:
                    radius = 0.5 * length
            else:
                self.rejected_failures += trial is None
                radius = length * _shrink(point, trial, step)
                just_rejected = True
            self._report(iteration, point, radius)
            if radius < self.settings.min_radius:
                status, reason = self._stalled(trial, "trust region below its minimum")
                break
        else:
            reason = f"{self.settings.max_iterations} outer iterations"
        return self._result(point, status, reason)

    def _stalled(self, trial: _Point | None, reason: str) -> tuple[SolveStatus, str]:
        """How a run that can no longer step ends: converged when its last trial was solved
        and did not decrease V; not an optimum when its last trial had a task whose inner
        solve failed (the region shrank for want of solutions, not of decrease: the TIAGo arm
        once "converged" at its start after 11 rejected trials)."""
        if trial is not None:
            return SolveStatus.CONVERGED, reason
        return SolveStatus.MAX_ITER, (
            f"{reason}: the last trial designs had tasks whose inner solves failed, so this "
            "design is not shown to be an optimum"
        )

    # -- one evaluation -------------------------------------------------------------------------

    def _evaluate(self, gamma: Vector) -> tuple[_Point | None, list[TaskOutcome]]:
        gamma = np.clip(gamma, self.lower, self.upper)
        outcomes = self.latest = self.shares.evaluate(gamma, self.cancel, self._tasks_done())
        self.inner_iterations += sum(o.iterations for o in outcomes)
        failed = [o for o in outcomes if not o.usable]
        if failed or len(outcomes) < len(self.problem.tasks):
            return None, failed
        values = [o.value for o in outcomes if o.value is not None]
        return (
            _Point(
                gamma=gamma,
                outcomes=outcomes,
                value=float(sum(v.value for v in values)),
                gradient=np.sum([v.gradient for v in values], axis=0),
                hessian=np.sum([v.hessian for v in values], axis=0),
            ),
            failed,
        )

    def _stronger_starts(self, gamma: Vector) -> list[Vector]:
        """Designs to start from when a task has no usable solution at `gamma` (too weak to
        move it: a 6-DoF arm's shoulder at the paper's 0.8 kg / 15): each motor mass
        `STRONGER_STEPS` of the way to its upper bound, each ratio that share of the way to its
        upper bound in log scale, halved (so 15 -> 24 -> 39 of at most 100)."""
        nv = self.problem.robot.nv
        mass, ratio = gamma[:nv], gamma[nv:]
        top_mass, top_ratio = self.upper[:nv], self.upper[nv:]
        starts = []
        for share in STRONGER_STEPS:
            stronger_mass = mass + share * (top_mass - mass)
            stronger_ratio = ratio * (top_ratio / ratio) ** (share / 2.0)
            starts.append(np.concatenate([stronger_mass, stronger_ratio]))
        return starts

    def _tasks_done(self) -> Callable[[int], None] | None:
        """Tells `on_tasks` (done, total) from 0 as the trial's tasks finish."""
        on_tasks = self.on_tasks
        if on_tasks is None:
            return None
        total, done = len(self.problem.tasks), [0]
        on_tasks(0, total)

        def finished(count: int) -> None:
            done[0] += count
            on_tasks(done[0], total)

        return finished

    def _step(self, point: _Point, scale: Vector, radius: float) -> tuple[Vector, float]:
        """The scaled subproblem's step (unscaled) and the decrease the model predicts."""
        gradient = point.gradient * scale
        hessian = point.hessian * np.outer(scale, scale)
        lower = np.maximum((self.lower - point.gamma) / scale, -radius)
        upper = np.minimum((self.upper - point.gamma) / scale, radius)
        scaled = solve_box_qp(gradient, hessian, np.minimum(lower, 0.0), np.maximum(upper, 0.0))
        return scaled * scale, -model_value(gradient, hessian, scaled)

    def projected_gradient(self, point: _Point, scale: Vector) -> float:
        """max |clip(y - grad_y V) - y| over the scaled design y = gamma / scale."""
        y, gradient = point.gamma / scale, point.gradient * scale
        projected = np.clip(y - gradient, self.lower / scale, self.upper / scale) - y
        return float(np.abs(projected).max())

    def _converged(self, point: _Point, scale: Vector) -> str:
        measure = self.projected_gradient(point, scale)
        limit = self.settings.tolerance * (1.0 + abs(point.value))
        if measure <= limit:
            return f"projected gradient {measure:.1e} within {limit:.1e}"
        return ""

    def _cancelled(self) -> bool:
        return self.cancel is not None and self.cancel()

    # -- reporting ------------------------------------------------------------------------------

    def _report(self, iteration: int, point: _Point, radius: float) -> None:
        scale = np.maximum(np.abs(point.gamma), 1e-3)
        report = IterationReport(
            iteration=iteration,
            objective=point.value,
            primal_infeasibility=max(o.violation for o in point.outcomes),
            dual_infeasibility=self.projected_gradient(point, scale),
            barrier_parameter=float("nan"),
            step_size=radius,
            elapsed=time.perf_counter() - self.started,
            solver="decomposed",
        )
        self.log.append(report)
        if self.on_iteration is not None:
            self.on_iteration(report)

    def _result(self, point: _Point, status: SolveStatus, reason: str) -> SolveResult:
        parts = self.shares.results()
        tasks = self.problem.tasks
        combined = combine_task_results(parts, tasks, time.perf_counter() - self.started)
        design = Design.from_vector(point.gamma)
        outer = len(self.log) - 1
        code = (
            f"decomposed: {status.value} after {outer} outer iterations "
            f"({self.inner_iterations} inner iterations): {reason}"
        )
        # Not the fits' range at the design: the run's design flags say it per joint
        # (`codesign.studies.flags.design_flags`), for either method; said here too, without
        # the joint, it was a second line of the same warning at the end of a batch run.
        warnings = [*self.start_warnings, *combined.warnings]
        if self.rejected_failures:
            warnings.append(
                f"{self.rejected_failures} trial designs had a task whose inner solve failed; "
                "the step was shrunk"
            )
        worst = combined.status if not combined.status.usable else status
        if status is SolveStatus.CANCELLED:
            worst = SolveStatus.CANCELLED
        return dataclasses.replace(
            combined,
            status=worst,
            return_code=code,
            iterations=outer,
            design=design,
            actuators=tuple(self.problem.actuation.for_design(design)),
            objective=point.value,
            iteration_log=tuple(self.log),
            warnings=tuple(dict.fromkeys(warnings)),
        )

    def _first_failed(self, failed: list[TaskOutcome]) -> SolveResult:
        """No usable start: every task must solve at the initial design (or it was cancelled)."""
        cancelled = self._cancelled()
        names = ", ".join(self.problem.tasks[o.index].name for o in failed[:5])
        code = (
            "decomposed: cancelled at the initial design"
            if cancelled
            else f"decomposed: no usable solution of {names} at the initial design"
            + (" nor at a stronger one" if self.start_warnings else "")
        )
        parts = [o.result for o in self.latest if o.result is not None]
        if not parts:  # cancelled before any task finished: the initial trajectories
            from codesign.solvers.solve import evaluate_baseline

            parts = [evaluate_baseline(self.problem, design=Design.from_vector(self.start))]
            combined = parts[0]
        else:
            combined = combine_task_results(parts, self.problem.tasks, 0.0)
        return dataclasses.replace(
            combined,
            status=SolveStatus.CANCELLED if cancelled else SolveStatus.FAILED,
            return_code=code,
            iterations=0,
            wall_time=time.perf_counter() - self.started,
        )
