"""Gearhead mass regressed on the catalogue: a smooth function of motor size and gear ratio.

The paper uses one nominal gearhead mass and names it a limitation: the mass is "accurate only
within the same number of reduction stages". A gearhead's mass grows with its size (which
follows the motor it takes) and with its stage count (which follows log n). Over every
catalogue (motor, gearhead) pair, the power law ``m_g = c m^p n^q`` is fitted by least squares in
log space (`catalogues.power_law`), smooth in both design variables, so the NLP can trade a
lighter low-ratio gearhead against a heavier high-ratio one. The session key
``catalogue.gearhead_mass_model = "fitted"`` uses it instead of the nominal mass
(`catalogues.fits.nominal_gearhead_mass`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence

from catalogues.errors import CatalogueError
from catalogues.fits import fittable_motors
from catalogues.friction import _pairs
from catalogues.power_law import PowerLaw, fit_power_law
from catalogues.records import Catalogue, GearheadRecord

FIT_MIN_MOTOR_MASS = 0.09
"""kg: pairs of lighter motors are left out of the fit. The designs start at 0.1 kg (the
inertia fit turns negative below 0.085 kg), and the tiny EC 10-32 flat motors with their GP 6-22
gearheads bend one power law away from the design's range: fitted over every pair it
overestimated the gearheads of the 0.6-1 kg motors by a median 32 %; over these, 3 %."""
GEARHEAD_MASS_MODELS = ("nominal", "fitted")
"""``nominal``: one fixed mass (the paper's); ``fitted``: `fit_gearhead_mass`."""


def fit_gearhead_mass(
    catalogue: Catalogue,
    families: Iterable[str] | None = None,
    voltages: Iterable[float] | None = None,
    *,
    extra_pairings: Mapping[str, Sequence[str]] | None = None,
) -> PowerLaw:
    """``m_g(m, n)`` in kg over the pairs of the fitted motors (as for the friction fits) of at
    least `FIT_MIN_MOTOR_MASS`.

    Raises:
        CatalogueError: no pair with a gearhead mass.
    """
    samples = pair_samples(
        catalogue, families, voltages, lambda gearhead: gearhead.mass, extra_pairings=extra_pairings
    )
    if not samples:
        raise CatalogueError(
            "no motor + gearhead pair with a gearhead mass to fit the gearhead mass on",
            hint="use catalogue.gearhead_mass_model = 'nominal', or widen the motor families",
        )
    return fit_power_law("gearhead_mass", "kg", samples)


def pair_samples(
    catalogue: Catalogue,
    families: Iterable[str] | None,
    voltages: Iterable[float] | None,
    value: Callable[[GearheadRecord], float],
    *,
    extra_pairings: Mapping[str, Sequence[str]] | None = None,
) -> list[tuple[float, float, float]]:
    """(motor mass, ratio, `value` of the gearhead) over the (motor, gearhead) pairs of the
    fitted motors (as for the friction fits) of at least `FIT_MIN_MOTOR_MASS`, where the
    gearhead gives a positive value."""
    motors = [m for m in fittable_motors(catalogue, families, voltages) if m.part_number]
    samples = []
    for motor, gearhead in _pairs(catalogue, motors, extra_pairings):
        number = value(gearhead)
        if math.isfinite(number) and number > 0.0 and motor.mass >= FIT_MIN_MOTOR_MASS:
            samples.append((motor.mass, gearhead.ratio, number))
    return samples
