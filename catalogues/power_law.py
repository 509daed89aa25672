"""Power laws ``c m^p n^q`` fitted by least squares in log space (the friction regressions).

Power laws stay positive for every ``m, n > 0``, unlike the linear motor fits, and ``**`` works
on floats, numpy arrays and casadi symbols. R^2 is reported in log space.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from catalogues.errors import CatalogueError


@dataclass(frozen=True, slots=True)
class PowerLaw:
    """A regression ``coefficient * mass**mass_exponent * ratio**ratio_exponent``."""

    name: str
    coefficient: float
    mass_exponent: float
    ratio_exponent: float
    r_squared: float
    """Coefficient of determination of the log-space fit (1.0 for a constant)."""
    count: int
    unit: str

    def __call__(self, mass: Any, ratio: Any) -> Any:
        """Evaluate at motor mass (kg) and gear ratio: floats, numpy arrays or casadi symbols."""
        return self.coefficient * mass**self.mass_exponent * ratio**self.ratio_exponent


def fit_power_law(name: str, unit: str, samples: Sequence[tuple[float, float, float]]) -> PowerLaw:
    """Least squares of log(value) on log(mass) and log(ratio); constant regressors drop out.

    Args:
        name: Which coefficient (for messages).
        unit: Unit of the value.
        samples: (motor mass in kg, gear ratio, value) triples; all must be positive.
    """
    if not samples:
        raise CatalogueError(
            f"no data to fit the {name} friction",
            hint="widen the motor families, or pair gearhead families explicitly",
        )
    data = np.log(np.asarray(samples, dtype=float))
    logs, target = [data[:, 0], data[:, 1]], data[:, 2]
    used = [bool(np.ptp(column) > 1e-12) for column in logs]
    design = np.column_stack(
        [np.ones(len(samples))] + [c for c, u in zip(logs, used, strict=True) if u]
    )
    solution, *_ = np.linalg.lstsq(design, target, rcond=None)
    exponents = iter(solution[1:])
    mass_exponent, ratio_exponent = (float(next(exponents)) if u else 0.0 for u in used)
    residual = float(np.sum((target - design @ solution) ** 2))
    total = float(np.sum((target - target.mean()) ** 2))
    return PowerLaw(
        name=name,
        coefficient=float(np.exp(solution[0])),
        mass_exponent=mass_exponent,
        ratio_exponent=ratio_exponent,
        r_squared=1.0 - residual / total if total > 0.0 else 1.0,
        count=len(samples),
        unit=unit,
    )
