"""The trust-region subproblem: a small box-constrained quadratic, convex or not.

min_s  g.s + s.H s / 2   subject to  lower <= s <= upper  (lower <= 0 <= upper)

The box is the design bounds intersected with the trust region (an infinity-norm region, so a
box too). From the Cauchy point (the model's minimum along the projected steepest-descent
path, which is what the trust-region method's convergence rests on) the free variables take
Newton steps where the reduced model is convex and steps along its most negative curvature
where it is not, each projected onto the box and kept only if the model decreases. The
problem has 2 nv variables (6 to 14), so dense algebra is the right tool.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

Vector = npt.NDArray[np.float64]
Matrix = npt.NDArray[np.float64]

IMPROVEMENT_STEPS = 30
"""Newton or curvature steps after the Cauchy point at most."""
BACKTRACKS = 20


def model_value(gradient: Vector, hessian: Matrix, step: Vector) -> float:
    """g.s + s.H s / 2."""
    return float(gradient @ step + 0.5 * step @ hessian @ step)


def cauchy_point(gradient: Vector, hessian: Matrix, lower: Vector, upper: Vector) -> Vector:
    """The model's minimum along s(t) = clip(-t g, lower, upper), t >= 0 (piece by piece)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        limits = np.where(
            gradient < 0, upper / -gradient, np.where(gradient > 0, lower / -gradient, np.inf)
        )
    breaks = np.unique(np.concatenate([[0.0], limits[np.isfinite(limits)]]))
    best, best_value = np.zeros_like(gradient), 0.0
    for start, end in zip(breaks, [*breaks[1:], np.inf], strict=True):
        point = np.clip(-start * gradient, lower, upper)
        direction = np.where(limits > start, -gradient, 0.0)
        slope = float((gradient + hessian @ point) @ direction)
        curvature = float(direction @ hessian @ direction)
        if not direction.any():
            break
        if curvature > 0:
            t = min(max(-slope / curvature, 0.0), end - start)
        else:
            t = end - start if slope < 0 else 0.0
        if not np.isfinite(t):
            t = 0.0
        candidate = np.clip(point + t * direction, lower, upper)
        value = model_value(gradient, hessian, candidate)
        if value < best_value:
            best, best_value = candidate, value
        if curvature > 0 and -slope / curvature < end - start:
            break  # the minimum lies inside this piece; later pieces start higher
    return best


def solve_box_qp(gradient: Vector, hessian: Matrix, lower: Vector, upper: Vector) -> Vector:
    """A step that decreases the model at least as much as the Cauchy point."""
    step = cauchy_point(gradient, hessian, lower, upper)
    value = model_value(gradient, hessian, step)
    extent = float(np.max(upper - lower, initial=0.0))
    for _ in range(IMPROVEMENT_STEPS):
        direction = _free_direction(gradient + hessian @ step, hessian, step, lower, upper, extent)
        if direction is None:
            break
        improved = False
        length = 1.0
        for _ in range(BACKTRACKS):
            candidate = np.clip(step + length * direction, lower, upper)
            candidate_value = model_value(gradient, hessian, candidate)
            if candidate_value < value - 1e-14 * max(1.0, abs(value)):
                step, value, improved = candidate, candidate_value, True
                break
            length *= 0.5
        if not improved:
            break
    return step


def _free_direction(
    slope: Vector, hessian: Matrix, step: Vector, lower: Vector, upper: Vector, extent: float
) -> Vector | None:
    """Newton (convex) or negative-curvature direction in the variables not held at a bound."""
    span = np.maximum(upper - lower, 1e-300)
    held = ((step - lower <= 1e-12 * span) & (slope > 0)) | (
        (upper - step <= 1e-12 * span) & (slope < 0)
    )
    free = ~held
    if not free.any() or not np.any(slope[free]):
        return None
    reduced = hessian[np.ix_(free, free)]
    eigenvalues, eigenvectors = np.linalg.eigh(reduced)
    direction = np.zeros_like(step)
    if eigenvalues[0] > 1e-12 * max(1.0, float(np.abs(eigenvalues).max())):
        direction[free] = -np.linalg.solve(reduced, slope[free])
    else:
        curve = eigenvectors[:, 0]
        if curve @ slope[free] > 0:
            curve = -curve
        direction[free] = curve * extent  # to the boundary; the search shortens it
    return direction
