"""Gearhead strength regressed on the catalogue: the max intermittent output torque of a design.

The continuous co-design had no gearhead-strength limit; component selection imposed the
gearhead's ratings only afterwards. With the `efficiency` friction model the default run put the
shoulder at 1.0 kg / 12.7:1, whose peak joint torque n tau_m was 27 % above the 22.5 N m of the
GP 52 C two-stage gearhead (the only gearhead family for those motors), and selection rejected
every shoulder pair. A gearhead's strength grows with its size (which follows the motor it takes)
and with its stage count (which follows log n), so, as for the gearhead mass
(`catalogues.gearhead_mass`), the power law ``T_int = c m^p n^q`` is fitted by least squares in
log space over the catalogue's (motor, gearhead) pairs. The co-design then holds
``|n tau_m| <= T_int(m, n)`` at every node (session key ``catalogue.gearhead_torque_model =
"fitted"``, `codesign.model.actuation.gearhead_torque_residuals`).

The least-squares fit is central: about half the pairs at a given (m, n) are rated below it
(R^2 0.71 over the default EC flat pairs), so the co-design could settle where no real gearhead
of the chosen families is as strong (arm6's shoulder: 24.5 N m promised at 1 kg and 19.7:1, the
GP 52 C two-stage carries 22.5). The default law (``fitted``) is therefore an envelope that real
parts reach: the same exponents, the coefficient lowered to the `ENVELOPE_QUANTILE` quantile of
the log residuals, so that 75 % of the pairs are rated at or above it (the GP 52 C two-stage
over its whole ratio range, 12.25-26:1, on the 1 kg motors). A strict lower envelope is not
useful: strength is a staircase in the stage count, and the weak one-stage heads (6 N m at 4.3:1
beside 22.5 N m at 12.25:1 on the same motor) would pull a smooth law down to half of what
two-stage parts carry. ``central`` keeps the least-squares fit.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from catalogues.errors import CatalogueError
from catalogues.gearhead_mass import pair_samples
from catalogues.power_law import PowerLaw, fit_power_law
from catalogues.records import Catalogue

GEARHEAD_TORQUE_MODELS = ("fitted", "central", "none")
"""``fitted``: the envelope law (`fit_gearhead_torque`, `ENVELOPE_QUANTILE`) bounds the joint
torque; ``central``: the least-squares fit does; ``none``: no gearhead limit in the continuous
co-design (selection alone checks the ratings)."""
DEFAULT_GEARHEAD_TORQUE_MODEL = "fitted"
ENVELOPE_QUANTILE = 0.25
"""Share of the catalogue's pairs rated below the envelope law (the rest reach it)."""


def fit_gearhead_torque(
    catalogue: Catalogue,
    families: Iterable[str] | None = None,
    voltages: Iterable[float] | None = None,
    *,
    extra_pairings: Mapping[str, Sequence[str]] | None = None,
    quantile: float | None = ENVELOPE_QUANTILE,
) -> PowerLaw:
    """``T_int(m, n)`` in N m (joint side) over the pairs the gearhead mass is fitted on.

    Args:
        catalogue: Where the pairs come from.
        families: Motor families fitted on (None: the default bare motors).
        voltages: Nominal voltages fitted on (None: all).
        extra_pairings: Motor family -> gearhead families paired beyond maxon's lists.
        quantile: The envelope: the least-squares law lowered until this share of the pairs is
            rated below it (`ENVELOPE_QUANTILE`); None keeps the central least-squares fit.
            Its R^2 is the central fit's.

    Raises:
        CatalogueError: no pair with a max intermittent torque.
    """
    samples = pair_samples(
        catalogue,
        families,
        voltages,
        lambda gearhead: gearhead.intermittent_torque,
        extra_pairings=extra_pairings,
    )
    if not samples:
        raise CatalogueError(
            "no motor + gearhead pair with a max intermittent torque to fit the gearhead "
            "strength on",
            hint="use catalogue.gearhead_torque_model = 'none', or give the gearheads a "
            "max_intermittent_torque_Nm",
        )
    law = fit_power_law("gearhead_peak_torque", "N m", samples)
    if quantile is None:
        return law
    data = np.asarray(samples, dtype=float)
    residual = np.log(data[:, 2]) - np.log(law(data[:, 0], data[:, 1]))
    shift = float(np.exp(np.quantile(residual, quantile)))
    return dataclasses.replace(law, coefficient=law.coefficient * shift)
