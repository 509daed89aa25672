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

The law is a central fit, not an envelope: about half the pairs at a given (m, n) are rated
below it (R^2 0.71 over the default EC flat pairs), so it steers the design towards ratios real
gearheads carry; selection still checks each part's own rating.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from catalogues.errors import CatalogueError
from catalogues.gearhead_mass import pair_samples
from catalogues.power_law import PowerLaw, fit_power_law
from catalogues.records import Catalogue

GEARHEAD_TORQUE_MODELS = ("fitted", "none")
"""``fitted``: `fit_gearhead_torque` bounds the joint torque; ``none``: no gearhead limit in the
continuous co-design (selection alone checks the ratings, as before)."""
DEFAULT_GEARHEAD_TORQUE_MODEL = "fitted"


def fit_gearhead_torque(
    catalogue: Catalogue,
    families: Iterable[str] | None = None,
    voltages: Iterable[float] | None = None,
    *,
    extra_pairings: Mapping[str, Sequence[str]] | None = None,
) -> PowerLaw:
    """``T_int(m, n)`` in N m (joint side) over the pairs the gearhead mass is fitted on.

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
    return fit_power_law("gearhead_peak_torque", "N m", samples)
