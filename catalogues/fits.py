"""Linear regressions of motor parameters on motor mass, as in the paper's actuation model.

Each fit is an ordinary least-squares line ``value = intercept + slope * mass`` over the bare
motors (no integrated electronics) that have a mass and the fitted value; every fit uses all such
rows, so the counts may differ between fits. Rows that repeat one winding (same
`MotorRecord.winding` key: the full maxon range lists many bearing, sensor and sterilisable
variants of a winding) count once, by their first row in file order (`distinct_windings`).
A fit is pure arithmetic, so it evaluates floats, numpy arrays and casadi symbols alike.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from catalogues.errors import CatalogueError
from catalogues.records import Catalogue, MotorRecord

OFFICIAL_PREFIX = "official maxon"
"""`MotorRecord.source_kind` prefix of rows copied from maxon's own pages."""

FIT_TABLE_HEADER: tuple[str, ...] = (
    "parameter",
    "slope",
    "intercept",
    "R^2",
    "mass range [kg]",
    "count",
    "unit",
)

_FITTED: tuple[tuple[str, str, Callable[[MotorRecord], float]], ...] = (
    ("rotor_inertia", "kg m^2", lambda m: m.rotor_inertia),
    ("motor_constant", "N m/sqrt(W)", lambda m: m.motor_constant),
    ("nominal_power", "W", lambda m: m.nominal_power),
    ("nominal_torque", "N m", lambda m: m.nominal_torque),
    ("stall_torque", "N m", lambda m: m.stall_torque),
)
"""(name, unit, getter) of each fitted motor parameter."""


@dataclass(frozen=True, slots=True)
class LinearFit:
    """A least-squares line ``intercept + slope * mass`` of one motor parameter on mass in kg."""

    name: str
    slope: float
    """Change of the parameter per kg of motor mass, in `unit`/kg."""
    intercept: float
    """Value at zero mass, in `unit`."""
    r_squared: float
    """Coefficient of determination, in [0, 1]."""
    mass_min: float
    """Lightest motor in the fit, kg."""
    mass_max: float
    """Heaviest motor in the fit, kg."""
    count: int
    """Number of motors the fit uses."""
    unit: str

    def __call__(self, mass: Any) -> Any:
        """Evaluate at `mass` (kg): a float, a numpy array or a casadi SX/MX expression."""
        return self.intercept + self.slope * mass

    @property
    def zero_mass(self) -> float:
        """Mass in kg at which the line crosses zero (NaN for a flat line)."""
        return -self.intercept / self.slope if self.slope != 0.0 else math.nan


@dataclass(frozen=True, slots=True)
class MotorFits:
    """The five regressions of the actuation model, fitted on one selection of motors."""

    rotor_inertia: LinearFit
    motor_constant: LinearFit
    nominal_power: LinearFit
    nominal_torque: LinearFit
    stall_torque: LinearFit
    mass_range: tuple[float, float]
    """Masses in kg (lightest, heaviest) covered by every one of the five fits."""

    @property
    def fits(self) -> tuple[LinearFit, ...]:
        """The five fits in a fixed order (inertia, K_m, power, nominal and stall torque)."""
        return (
            self.rotor_inertia,
            self.motor_constant,
            self.nominal_power,
            self.nominal_torque,
            self.stall_torque,
        )

    def warnings_for(self, mass: float) -> tuple[str, ...]:
        """Messages for a motor mass (kg) outside the fitted range or with non-positive values."""
        messages: list[str] = []
        low, high = self.mass_range
        if not low <= mass <= high:
            messages.append(
                f"motor mass {mass:.3g} kg is outside the fitted range {low:.3g} to {high:.3g} kg; "
                "the linear fits extrapolate there"
            )
        for fit in self.fits:
            value = float(fit(mass))
            if value <= 0.0:
                messages.append(
                    f"fitted {fit.name} is {value:.3g} {fit.unit} (not positive) at {mass:.3g} kg"
                )
        return tuple(messages)


def distinct_windings(motors: Iterable[MotorRecord]) -> tuple[MotorRecord, ...]:
    """The first row of each winding, in order; rows with an empty key are each their own.

    The first row, not an average, so every sample is a real catalogue part (its part number
    still finds its gearheads for the friction fit).
    """
    seen: set[str] = set()
    kept = []
    for motor in motors:
        if motor.winding and motor.winding in seen:
            continue
        seen.add(motor.winding)
        kept.append(motor)
    return tuple(kept)


def fittable_motors(
    catalogue: Catalogue,
    families: Iterable[str] | None = None,
    voltages: Iterable[float] | None = None,
    *,
    official_only: bool = False,
) -> tuple[MotorRecord, ...]:
    """The bare motors with a mass that the regressions may use, one row per winding.

    Args:
        catalogue: Where the motors come from.
        families: Motor families to use; ``None`` uses all.
        voltages: Nominal voltages (V) to use; ``None`` uses all.
        official_only: Use only rows copied from maxon's own pages (`OFFICIAL_PREFIX`).
    """
    return distinct_windings(
        motor
        for motor in catalogue.filter_motors(families, voltages, bare_only=True)
        if math.isfinite(motor.mass)
        and (not official_only or motor.source_kind.startswith(OFFICIAL_PREFIX))
    )


def _fit_line(
    name: str, unit: str, masses: list[float], values: list[float], chosen: str = ""
) -> LinearFit:
    """Least-squares line through (mass, value) pairs; `chosen` says which motors, for errors."""
    if len(masses) < 2 or min(masses) == max(masses):
        raise CatalogueError(
            f"cannot fit {name}{chosen}: {len(masses)} bare motor(s) with a mass and a {name} "
            f"value ({len(set(masses))} distinct mass(es)); a line needs two distinct masses",
            hint="widen the motor families or voltages used for the fit",
        )
    x, y = np.asarray(masses), np.asarray(values)
    design = np.column_stack([x, np.ones_like(x)])
    (slope, intercept), *_ = np.linalg.lstsq(design, y, rcond=None)
    residual = float(np.sum((y - (intercept + slope * x)) ** 2))
    total = float(np.sum((y - y.mean()) ** 2))
    r_squared = 1.0 - residual / total if total > 0.0 else 1.0
    return LinearFit(
        name=name,
        slope=float(slope),
        intercept=float(intercept),
        r_squared=r_squared,
        mass_min=float(x.min()),
        mass_max=float(x.max()),
        count=len(masses),
        unit=unit,
    )


def fit_motors(
    catalogue: Catalogue,
    families: Iterable[str] | None = None,
    voltages: Iterable[float] | None = None,
    *,
    official_only: bool = False,
) -> MotorFits:
    """Fit rotor inertia, K_m, nominal power, nominal torque and stall torque on motor mass.

    Args:
        catalogue: Where the motors come from.
        families: Motor families to fit on; ``None`` uses all (the bundled EC flat series).
        voltages: Nominal voltages (V) to fit on; ``None`` uses all.
        official_only: Use only rows copied from maxon's own pages.

    Raises:
        CatalogueError: fewer than two usable motors for one of the fits.
    """
    families, voltages = _listed(families), _listed(voltages)
    motors = fittable_motors(catalogue, families, voltages, official_only=official_only)
    chosen = _choice_text(families, voltages)
    fits: dict[str, LinearFit] = {}
    for name, unit, getter in _FITTED:
        rows = [(m.mass, getter(m)) for m in motors if math.isfinite(getter(m))]
        fits[name] = _fit_line(name, unit, [r[0] for r in rows], [r[1] for r in rows], chosen)
    low = max(fit.mass_min for fit in fits.values())
    high = min(fit.mass_max for fit in fits.values())
    return MotorFits(mass_range=(low, high), **fits)


def _listed(items: Iterable[Any] | None) -> list[Any] | None:
    return None if items is None else list(items)


def _choice_text(families: list[str] | None, voltages: list[float] | None) -> str:
    """`` on motor families 'EC 20 flat' at 12 V`` (empty when every motor is used)."""
    text = f" on motor families {', '.join(map(repr, families))}" if families else ""
    return text + (f" at {', '.join(f'{float(v):g}' for v in voltages)} V" if voltages else "")


def nominal_gearhead_mass(
    catalogue: Catalogue,
    families: Iterable[str] | None = None,
    voltages: Iterable[float] | None = None,
    *,
    gearhead_families: Iterable[str] | None = None,
    stages: int | None = None,
) -> float:
    """The fixed gearhead mass (kg) of the parametric model: a median over catalogue gearheads.

    By default the median is taken over every distinct gearhead the catalogue lists as compatible
    with the motors `fittable_motors` selects, so it describes the gearheads the fitted motors
    actually take. The median, not the mean, so a few heavy multi-stage parts do not dominate.
    The paper notes a fixed mass "is accurate only within the same number of reduction stages";
    pass `stages` to follow that, and `gearhead_families` to pair explicitly (e.g. ``["GP 52 C"]``
    for the EC 90 flat, which maxon lists with no gearhead).

    Args:
        catalogue: Where the parts come from.
        families: Motor families, as for `fit_motors`.
        voltages: Motor nominal voltages in V, as for `fit_motors`.
        gearhead_families: Use all gearheads of these families instead of the compatible ones.
        stages: Keep only gearheads with this number of stages.

    Raises:
        CatalogueError: no gearhead with a mass matches.
    """
    if gearhead_families is not None:
        candidates = catalogue.gearheads_in_families(gearhead_families)
    else:
        motors = [m for m in fittable_motors(catalogue, families, voltages) if m.part_number]
        candidates = tuple(
            dict.fromkeys(g for m in motors for g in catalogue.gearheads_for(m.part_number))
        )
    masses = [
        g.mass
        for g in candidates
        if math.isfinite(g.mass) and (stages is None or g.stages == stages)
    ]
    if not masses:
        raise CatalogueError(
            "no gearhead with a mass matches the motors, families and stages asked for",
            hint="name gearhead families explicitly, or drop the stage filter",
        )
    return float(statistics.median(masses))


def fit_table_rows(fits: MotorFits) -> tuple[tuple[str, ...], ...]:
    """Plain-text rows (see `FIT_TABLE_HEADER`) describing each fit, for a CLI table."""
    return tuple(
        (
            fit.name,
            f"{fit.slope:.4g}",
            f"{fit.intercept:.4g}",
            f"{fit.r_squared:.3f}",
            f"{fit.mass_min:.3g}-{fit.mass_max:.3g}",
            str(fit.count),
            fit.unit,
        )
        for fit in fits.fits
    )
