"""Gearhead efficiency regressed on the catalogue: the load-dependent gear loss.

A planetary gearhead loses energy mostly in proportion to the torque it transmits (tooth and
bearing friction under load), plus a small drag at no load. maxon gives each gearhead's maximum
efficiency eta (held at its rated torque). With the loss proportional to the transmitted torque,
the motor supplies ``tau_out / (n eta)`` when it drives the load and receives
``tau_out eta / n`` when the load drives it back (`codesign.model.actuation.gear_input_torque`).

Form. Each stage of a planetary train multiplies the efficiency by about the same factor, and a
train of ratio n has about ``log n / log n_stage`` stages, so ``eta = n^(-k)``: exactly 1 for
no reduction, falling per stage. The catalogue shows that bigger gearheads lose less per stage
(GP 52 C: 91 % on one stage, GP 10 A: 80 %), and the gearhead's size follows the motor it is
mounted on, so the loss exponent may also scale with motor mass: ``eta = n^(-k0 m^c)``. The mass
term is kept only where the data demands it: when it raises R^2 by at least `MASS_R2_GAIN`
(over the bundled catalogue it does: 0.67 -> 0.88 in log space; see `codesign-tui catalogue
fit`). Both forms are fitted by least squares on ``log(-log eta / log n)`` over every catalogue
motor + gearhead pair (a gearhead counts once per motor that takes it, as for the friction
fits). R^2 is that of ``log eta`` (the quantity the energy depends on).

What the catalogue does not give: the gearhead's own no-load drag. The drag kept with this model
is the motor's, from maxon's no-load current (`catalogues.friction`, viscous ``d_v``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from catalogues.errors import CatalogueError

MASS_R2_GAIN = 0.05
"""Least gain in R^2 (log eta) for the motor-mass term to be kept in the efficiency fit."""


@dataclass(frozen=True, slots=True)
class EfficiencyLaw:
    """``eta(m, n) = n ** (-loss_exponent * m ** mass_exponent)``, in (0, 1] for n >= 1."""

    loss_exponent: float
    """k0: the efficiency's log-log slope on the ratio at 1 kg of motor mass (-)."""
    mass_exponent: float
    """c: how the loss exponent scales with motor mass (0 when the mass term was not kept)."""
    r_squared: float
    """R^2 of log eta for the form kept."""
    r_squared_ratio_only: float
    """R^2 of log eta for the ratio-alone form ``n^(-k)`` (to show what the mass term adds)."""
    ratio_only_exponent: float
    """k of the ratio-alone form ``n^(-k)``."""
    count: int
    """Number of (motor, gearhead) pairs the fit uses."""
    mass_range: tuple[float, float]
    """Motor masses of the pairs, kg."""
    ratio_range: tuple[float, float]
    """Gear ratios of the pairs."""

    def __call__(self, mass: Any, ratio: Any) -> Any:
        """eta at motor mass (kg) and ratio: floats, numpy arrays or casadi symbols."""
        if self.mass_exponent == 0.0:
            return ratio ** (-self.loss_exponent)
        return ratio ** (-self.loss_exponent * mass**self.mass_exponent)

    @property
    def formula(self) -> str:
        """The law as text, for tables."""
        if self.mass_exponent == 0.0:
            return f"n^-{self.loss_exponent:.4g}"
        return f"n^-({self.loss_exponent:.4g} m^{self.mass_exponent:.3g})"


def _r_squared(target: np.ndarray, predicted: np.ndarray) -> float:
    total = float(np.sum((target - target.mean()) ** 2))
    residual = float(np.sum((target - predicted) ** 2))
    return 1.0 - residual / total if total > 0.0 else 1.0


def fit_gear_efficiency(samples: Sequence[tuple[float, float, float]]) -> EfficiencyLaw:
    """Fit `EfficiencyLaw` on (motor mass kg, ratio, max efficiency) triples.

    Pairs with a ratio of 1 (no reduction: no information on the loss per stage) or an
    efficiency outside (0, 1) are left out.

    Raises:
        CatalogueError: fewer than two usable pairs.
    """
    data = np.asarray(
        [s for s in samples if s[0] > 0.0 and s[1] > 1.0 and 0.0 < s[2] < 1.0], dtype=float
    ).reshape(-1, 3)
    if data.shape[0] < 2:
        raise CatalogueError(
            f"cannot fit the gear efficiency: {data.shape[0]} usable motor + gearhead pair(s)",
            hint="widen the motor families, or choose catalogue.friction_model = 'conservative'",
        )
    mass, ratio, eta = data.T
    log_eta, log_n = np.log(eta), np.log(ratio)
    # Ratio alone: log eta = -k log n, least squares through the origin.
    k = float(np.sum(-log_eta * log_n) / np.sum(log_n**2))
    r2_ratio = _r_squared(log_eta, -k * log_n)
    # With mass: log(-log eta / log n) = log k0 + c log m.
    target = np.log(-log_eta / log_n)
    design = np.column_stack([np.ones_like(mass), np.log(mass)])
    usable_mass = bool(np.ptp(np.log(mass)) > 1e-12)
    law_k, law_c, r2 = k, 0.0, r2_ratio
    if usable_mass:
        (log_k0, c), *_ = np.linalg.lstsq(design, target, rcond=None)
        k0 = float(np.exp(log_k0))
        r2_mass = _r_squared(log_eta, -k0 * mass**c * log_n)
        if r2_mass >= r2_ratio + MASS_R2_GAIN:
            law_k, law_c, r2 = k0, float(c), r2_mass
    return EfficiencyLaw(
        loss_exponent=law_k,
        mass_exponent=law_c,
        r_squared=r2,
        r_squared_ratio_only=r2_ratio,
        ratio_only_exponent=k,
        count=int(data.shape[0]),
        mass_range=(float(mass.min()), float(mass.max())),
        ratio_range=(float(ratio.min()), float(ratio.max())),
    )
