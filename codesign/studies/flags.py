"""Warnings a result carries beyond its solver status: missed targets and doubtful designs.

A solver that reports `converged` has found a point where its optimality conditions hold; that
point may still leave a task's payload away from its target (the target is a soft cost,
w_pos |p* - p(T)|^2, and a poor local optimum can prefer paying it), or put a motor where the
catalogue fits have no data. These checks say so, per task and per joint.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from codesign.model.design import Design, DesignBounds, ParametricActuation
from codesign.numbers import fixed, fixed_range
from codesign.ocp.results import TaskTrajectory

MISS_TOLERANCE = 1e-3
"""m. A task whose payload ends farther than this from its target has missed it.

At the paper's w_pos = 1e6 J/m^2 a 1 mm miss costs 1 J, a tenth of a typical task's cost, while
tasks that reach their target end within about 0.05 mm of it; a miss beyond 1 mm is a task the
optimiser gave up on, not a rounding of the soft target cost."""

BOUND_TOLERANCE = 1e-3
"""Relative distance from a design bound within which a design value counts as at the bound."""


@dataclass(frozen=True, slots=True)
class TaskMiss:
    """A task whose payload ended away from its target."""

    index: int
    """Position of the task in the result, from 0."""
    name: str
    distance: float
    """Distance of the payload from the target at T, m."""
    cost: float
    """The task's cost, of which w_pos distance^2 is the miss."""

    def describe(self) -> str:
        """One line, e.g. `task 7 missed its target by 70.1 mm (cost 4,882)`."""
        return (
            f"{self.name} missed its target by {1e3 * self.distance:.1f} mm (cost {self.cost:,.0f})"
        )


def task_misses(
    tasks: Sequence[TaskTrajectory], *, tolerance: float = MISS_TOLERANCE
) -> tuple[TaskMiss, ...]:
    """The tasks of a result whose payload ended more than `tolerance` (m) from the target."""
    return tuple(
        TaskMiss(index, task.name, float(task.position_error), float(task.cost))
        for index, task in enumerate(tasks)
        if task.position_error > tolerance
    )


@dataclass(frozen=True, slots=True)
class DesignFlag:
    """A design value at a bound of the optimisation or outside the data behind the fits."""

    joint: str
    quantity: str
    """`motor_mass` or `gear_ratio`."""
    value: float
    """kg for motor_mass, - for gear_ratio."""
    kind: str
    """`at_lower_bound`, `at_upper_bound` or `outside_fits`."""
    message: str


def design_flags(
    design: Design,
    bounds: DesignBounds,
    actuation: ParametricActuation,
    joint_names: Sequence[str],
) -> tuple[DesignFlag, ...]:
    """Every joint whose motor mass or ratio sits at a bound or outside the fitted data.

    A value at a bound means the optimiser wanted to go further: the design is bound-limited,
    not a free optimum. A value outside the fitted range means the actuator parameters there
    are extrapolated from the catalogue regressions.
    """
    flags: list[DesignFlag] = []
    for index, joint in enumerate(joint_names):
        mass = float(design.motor_mass[index])
        ratio = float(design.gear_ratio[index])
        for quantity, value, (low, high), unit in (
            ("motor_mass", mass, bounds.motor_mass, " kg"),
            ("gear_ratio", ratio, bounds.gear_ratio, ""),
        ):
            label = quantity.replace("_", " ")
            if value <= low * (1.0 + BOUND_TOLERANCE):
                kind, side = "at_lower_bound", f"lower bound {low:g}{unit}"
            elif value >= high * (1.0 - BOUND_TOLERANCE):
                kind, side = "at_upper_bound", f"upper bound {high:g}{unit}"
            else:
                continue
            message = (
                f"{joint}: {label} {value:.3g}{unit} is at its {side} "
                f"(DesignBounds.{quantity}): the optimum lies beyond it"
            )
            flags.append(DesignFlag(joint, quantity, value, kind, message))
        for message in actuation.fits.warnings_for(mass):
            flags.append(
                DesignFlag(joint, "motor_mass", mass, "outside_fits", f"{joint}: {message}")
            )
        low, high = actuation.friction.ratio_range
        if not low <= ratio <= high:
            message = (
                f"{joint}: gear ratio {fixed(ratio)} is outside the ratios "
                f"{fixed_range(low, high)} of the gearheads behind the friction fit; the fit "
                "extrapolates there"
            )
            flags.append(DesignFlag(joint, "gear_ratio", ratio, "outside_fits", message))
    return tuple(flags)
