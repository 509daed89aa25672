"""Drivetrain friction at the motor shaft, derived from catalogue data or from measurements.

The friction torque is ``tau_f = d_v * w_m + d_c * sign(w_m)`` at the motor side (the load the
motor overcomes). The catalogue has no friction figures, so both coefficients are derived:

Viscous ``d_v`` (motor). At no load the motor draws the no-load current ``I_0``, so its internal
loss torque at the no-load speed ``w_0`` is ``K_t I_0``. Treating it as viscous gives
``d_v = K_t I_0 / w_0``. The gearhead's own no-load drag is not in the catalogue and is left out.

Coulomb ``d_c`` (gearhead). maxon's max efficiency ``eta`` holds at the max continuous output
torque ``tau_c``. At an output torque ``tau_out`` the motor then supplies
``tau_out / (n eta)``, of which ``tau_out / n * (1/eta - 1)`` is lost. The loss is taken at the
pair's continuous operating point, ``tau_out = min(tau_c, n eta tau_nom)``. That is the gearhead's
rating, or what the motor can drive at its nominal torque ``tau_nom`` when that is less. So
``d_c = min(tau_c / n, eta tau_nom) * (1/eta - 1)``, which is at most ``(1 - eta) tau_nom``.
Without the ``min``, a small motor on a strong gearhead would get more friction than it has
torque (EC 32 flat 267121 on GP 32 C 166937: 1.8 x its nominal torque). A gear loss that is in
truth mostly load-dependent is treated as constant, so ``d_c`` is an upper bound. Measured values
should replace it when they exist (`MeasuredFriction`).

Three models (`FRICTION_MODELS`, chosen by the session key ``catalogue.friction_model``):

- ``conservative`` (above): ``d_v(m)``, ``d_c(m, n)`` as derived, an upper bound on the gear loss
  of a lightly loaded arm, and growing with motor mass.
- ``paper``: the paper's form, both coefficients power laws in the ratio alone, fitted on the same
  pair samples as ``conservative`` (the motor's share averaged over the motors each ratio is
  sold with).
- ``efficiency``: the gear loss proportional to the transmitted torque, from the gearhead's
  efficiency ``eta(m, n)`` regressed on the catalogue (`catalogues.gear_efficiency`), plus the
  motor's no-load drag ``d_v(m)``; no constant Coulomb term (the catalogue gives no no-load drag
  for the gearheads).

``efficiency`` is the default (`DEFAULT_FRICTION_MODEL`): it models how gearheads lose energy,
and since the co-design holds the fitted gearhead strength (`catalogues.gearhead_torque`) its
optimum is one the catalogue can build (before, the shoulder's joint torque outgrew every
GP 52 C and selection found no design).

A measured-friction file replaces whichever model is chosen (constant coefficients, no
load-dependent term).

Parametric model. Both coefficients are regressed as power laws, linear in log space:
``d_v = a m^b`` over the bare motors, and ``d_c = c m^p n^q`` over every (motor, gearhead) pair
the catalogue lists as compatible, plus any explicit pairings. Power laws stay positive for every
``m, n > 0``, unlike the linear motor fits. ``**`` works on floats, numpy arrays and casadi
symbols. R^2 is reported in log space.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from catalogues.errors import CatalogueError
from catalogues.fits import fittable_motors
from catalogues.gear_efficiency import EfficiencyLaw, fit_gear_efficiency
from catalogues.loading import CsvRow, read_rows
from catalogues.power_law import PowerLaw, fit_power_law
from catalogues.records import Catalogue, GearheadRecord, MotorRecord

PAPER_PAIRINGS: Mapping[str, tuple[str, ...]] = {"EC 90 flat": ("GP 52 C",)}
"""The paper's pairing of motor family -> gearhead families that maxon does not list."""
RATIO_MATCH = 0.005
"""Relative tolerance when a measured row is matched to a gearhead by ratio."""
MEASURED_COLUMNS = ("viscous_Nms_per_rad", "coulomb_Nm")
FRICTION_MODELS = ("conservative", "paper", "efficiency")
"""The drivetrain friction models (module docstring); the session key catalogue.friction_model."""
DEFAULT_FRICTION_MODEL = "efficiency"
"""What `fit_friction` and a session use when no model is named (module docstring)."""


@dataclass(frozen=True, slots=True)
class FrictionValues:
    """Friction coefficients of one motor + gearhead pair, at the motor shaft."""

    viscous: float
    """Viscous coefficient d_v in N m s/rad."""
    coulomb: float
    """Coulomb torque d_c in N m."""
    source: str
    """Where the values come from (catalogue derivation or measured file and row)."""
    efficiency: float = 1.0
    """Gear efficiency eta of the load-dependent loss (1: none, all loss in d_v and d_c)."""


@dataclass(frozen=True, slots=True)
class MeasuredFrictionRow:
    """One row of a measured-friction file (motor-side values)."""

    gearhead_part_number: str
    """Gearhead the row applies to; ``""`` when the row is given by ratio only."""
    ratio: float
    """Gear ratio the row applies to; NaN when the row is given by part number only."""
    viscous: float
    """N m s/rad."""
    coulomb: float
    """N m."""
    line: int
    """Row number in the file (header = 1)."""


@dataclass(frozen=True, slots=True)
class MeasuredFriction:
    """User-measured friction that overrides the catalogue derivation."""

    path: Path
    rows: tuple[MeasuredFrictionRow, ...]

    def for_gearhead(self, gearhead: GearheadRecord) -> FrictionValues | None:
        """The measured values for `gearhead`, by part number first, then by ratio; or None."""
        by_number = [r for r in self.rows if r.gearhead_part_number == gearhead.part_number]
        by_ratio = [
            r
            for r in self.rows
            if not r.gearhead_part_number and abs(r.ratio - gearhead.ratio) <= RATIO_MATCH * r.ratio
        ]
        matches = by_number or by_ratio
        if not matches:
            return None
        row = matches[0]
        return FrictionValues(row.viscous, row.coulomb, f"measured: {self.path} row {row.line}")


def _measured_row(row: CsvRow) -> MeasuredFrictionRow:
    part_number = row.text("gearhead_part_number")
    ratio = row.number("ratio")
    if not part_number and math.isnan(ratio):
        raise row.error("gearhead_part_number", "give a gearhead part number or a ratio")
    if ratio < 1.0:
        raise row.error("ratio", f"ratio {ratio:g} < 1", "give the reduction n >= 1")
    values = []
    for column in MEASURED_COLUMNS:
        value = row.number(column, required=True)
        if value <= 0.0:
            raise row.error(column, "friction must be positive", "measure or leave the row out")
        values.append(value)
    return MeasuredFrictionRow(part_number, ratio, values[0], values[1], row.line)


def load_measured_friction(path: Path | str) -> MeasuredFriction:
    """Load a measured-friction CSV (columns in ``catalogues/FORMAT.md``).

    Raises:
        CatalogueError: the file is missing or malformed (message names file, row and column).
    """
    path = Path(path)
    rows = read_rows(path, MEASURED_COLUMNS)
    if rows and not {"gearhead_part_number", "ratio"} & rows[0].cells.keys():
        raise CatalogueError(
            f"{path}: row 1 (header) needs a 'gearhead_part_number' or a 'ratio' column",
            hint="see catalogues/FORMAT.md",
        )
    return MeasuredFriction(path, tuple(_measured_row(row) for row in rows))


def pair_friction(motor: MotorRecord, gearhead: GearheadRecord) -> FrictionValues:
    """Catalogue-derived friction of a motor + gearhead pair (derivation in the module doc).

    Raises:
        CatalogueError: the motor lacks K_t, no-load current, no-load or nominal torque data, or
            the gearhead lacks its efficiency.
    """
    viscous = _motor_viscous(motor)
    eta = gearhead.max_efficiency
    input_torques = [gearhead.continuous_torque / gearhead.ratio, eta * motor.nominal_torque]
    usable = [t for t in input_torques if math.isfinite(t)]
    coulomb = min(usable) * (1.0 / eta - 1.0) if usable else math.nan
    if not math.isfinite(viscous) or not math.isfinite(coulomb):
        raise CatalogueError(
            f"cannot derive friction for motor {motor.label} with gearhead {gearhead.label}: "
            "the catalogue lacks torque constant, no-load data, nominal torque or efficiency",
            hint="supply measured friction for this pair (catalogues/FORMAT.md)",
        )
    return FrictionValues(viscous, coulomb, "derived from catalogue (no-load current, efficiency)")


def _motor_viscous(motor: MotorRecord) -> float:
    """``K_t I_0 / w_0`` in N m s/rad (NaN when a value is missing)."""
    if not motor.no_load_speed > 0.0:
        return math.nan
    return motor.torque_constant * motor.no_load_current / motor.no_load_speed


@dataclass(frozen=True, slots=True)
class FrictionModel:
    """Smooth friction coefficients d_v(m, n), d_c(m, n) and gear efficiency eta(m, n).

    `for_pair` gives the values of a real motor + gearhead pair, measured when the model holds a
    measurement for that gearhead, else derived from the catalogue the way `kind` says.
    """

    viscous: PowerLaw
    """d_v(m, n) in N m s/rad at the motor shaft."""
    coulomb: PowerLaw
    """d_c(m, n) in N m at the motor shaft."""
    mass_range: tuple[float, float]
    """Motor masses (kg) covered by the data of both fits; (0, inf) for measured friction."""
    ratio_range: tuple[float, float]
    """Gear ratios of the data behind the fits."""
    measured: MeasuredFriction | None = None
    kind: str = DEFAULT_FRICTION_MODEL
    """One of `FRICTION_MODELS` ("measured" when a measured file replaced the model)."""
    efficiency: EfficiencyLaw | None = None
    """eta(m, n) of the load-dependent gear loss; None: no such loss (eta = 1)."""

    @property
    def has_gear_loss(self) -> bool:
        """Whether the drive torque carries the load-dependent gear loss (eta < 1)."""
        return self.efficiency is not None

    def viscous_friction(self, mass: Any, ratio: Any) -> Any:
        """d_v in N m s/rad for motor mass (kg) and ratio; floats, arrays or casadi symbols."""
        return self.viscous(mass, ratio)

    def coulomb_friction(self, mass: Any, ratio: Any) -> Any:
        """d_c in N m for motor mass (kg) and ratio; floats, arrays or casadi symbols."""
        return self.coulomb(mass, ratio)

    def gear_efficiency(self, mass: Any, ratio: Any) -> Any:
        """eta for motor mass (kg) and ratio; 1.0 (a float) when the model has no gear loss."""
        return 1.0 if self.efficiency is None else self.efficiency(mass, ratio)

    def for_pair(self, motor: MotorRecord, gearhead: GearheadRecord) -> FrictionValues:
        """Friction of a catalogue pair: measured if available, else as `kind` derives it.

        ``conservative``: `pair_friction`. ``paper``: the ratio laws at the gearhead's ratio.
        ``efficiency``: the motor's no-load drag and the gearhead's own catalogue efficiency.
        """
        found = self.measured.for_gearhead(gearhead) if self.measured is not None else None
        if found is not None:
            return found
        if self.kind == "paper":
            n = gearhead.ratio
            return FrictionValues(
                float(self.viscous(1.0, n)), float(self.coulomb(1.0, n)), "paper: ratio fits"
            )
        if self.kind == "efficiency":
            viscous = _motor_viscous(motor)
            eta = gearhead.max_efficiency
            if not (math.isfinite(viscous) and 0.0 < eta <= 1.0):
                raise CatalogueError(
                    f"cannot derive friction for motor {motor.label} with gearhead "
                    f"{gearhead.label}: the catalogue lacks no-load data or efficiency",
                    hint="supply measured friction for this pair (catalogues/FORMAT.md)",
                )
            source = "derived from catalogue (no-load current, gearhead efficiency)"
            return FrictionValues(viscous, 0.0, source, efficiency=eta)
        return pair_friction(motor, gearhead)

    def warnings_for(self, mass: float, ratio: float) -> tuple[str, ...]:
        """Messages when (mass in kg, ratio) lies outside the data behind the fits."""
        messages = []
        for label, value, (low, high) in (
            ("motor mass", mass, self.mass_range),
            ("gear ratio", ratio, self.ratio_range),
        ):
            if not low <= value <= high:
                messages.append(
                    f"friction fit: {label} {value:.3g} is outside the data range "
                    f"{low:.3g}-{high:.3g}; the power law extrapolates there"
                )
        return tuple(messages)


def _pairs(
    catalogue: Catalogue,
    motors: Iterable[MotorRecord],
    extra_pairings: Mapping[str, Sequence[str]] | None,
) -> list[tuple[MotorRecord, GearheadRecord]]:
    """Compatible (motor, gearhead) pairs, plus every gearhead of an explicitly paired family."""
    extra = {k.casefold(): v for k, v in (extra_pairings or {}).items()}
    pairs = []
    for motor in motors:
        listed = list(catalogue.gearheads_for(motor.part_number)) if motor.part_number else []
        paired = catalogue.gearheads_in_families(extra.get(motor.family.casefold(), ()))
        pairs += [(motor, g) for g in dict.fromkeys(listed + list(paired))]
    return pairs


def fit_friction(
    catalogue: Catalogue,
    families: Iterable[str] | None = None,
    voltages: Iterable[float] | None = None,
    *,
    extra_pairings: Mapping[str, Sequence[str]] | None = None,
    measured: MeasuredFriction | None = None,
    kind: str = DEFAULT_FRICTION_MODEL,
) -> FrictionModel:
    """Fit the parametric friction model on catalogue data (or on measurements).

    Args:
        catalogue: Where the parts come from.
        families: Motor families, as for `catalogues.fits.fit_motors`.
        voltages: Motor nominal voltages in V, as for `fit_motors`.
        extra_pairings: Motor family -> gearhead families to pair beyond maxon's compatibility
            lists, e.g. `PAPER_PAIRINGS` (EC 90 flat with GP 52 C).
        measured: Measured friction. Its rows replace the catalogue derivation (whatever
            `kind`): the power laws are fitted on them against ratio alone, and
            `FrictionModel.for_pair` uses them.
        kind: One of `FRICTION_MODELS` (module docstring).

    Raises:
        CatalogueError: an unknown `kind`, no data to fit, or a measured row names a gearhead
            not in `catalogue`.
    """
    if kind not in FRICTION_MODELS:
        raise CatalogueError(
            f"unknown friction model {kind!r}; expected one of {', '.join(FRICTION_MODELS)}",
            hint="set catalogue.friction_model to one of them",
        )
    if measured is not None:
        return _fit_measured(catalogue, measured)
    motors = [m for m in fittable_motors(catalogue, families, voltages) if m.part_number]
    pairs = _pairs(catalogue, motors, extra_pairings)
    viscous = [(m.mass, 1.0, _motor_viscous(m)) for m in motors]
    viscous = [sample for sample in viscous if math.isfinite(sample[2])]
    coulomb = _coulomb_samples(pairs)
    viscous_law = fit_power_law("viscous", "N m s/rad", viscous)
    coulomb_law = fit_power_law("coulomb", "N m", coulomb)  # raises when there are no pairs
    mass_range = (
        max(min(v[0] for v in viscous), min(c[0] for c in coulomb)),
        min(max(v[0] for v in viscous), max(c[0] for c in coulomb)),
    )
    ratio_range = (min(c[1] for c in coulomb), max(c[1] for c in coulomb))
    if kind == "paper":
        # The paper's form: both coefficients on the ratio alone, over the pairs.
        pair_viscous = [(1.0, g.ratio, _motor_viscous(m)) for m, g in pairs]
        pair_viscous = [s for s in pair_viscous if math.isfinite(s[2]) and s[2] > 0.0]
        return FrictionModel(
            viscous=fit_power_law("viscous", "N m s/rad", pair_viscous),
            coulomb=fit_power_law("coulomb", "N m", [(1.0, n, d) for _, n, d in coulomb]),
            mass_range=mass_range,
            ratio_range=ratio_range,
            kind=kind,
        )
    if kind == "efficiency":
        efficiency = fit_gear_efficiency([(m.mass, g.ratio, g.max_efficiency) for m, g in pairs])
        return FrictionModel(
            viscous=viscous_law,
            coulomb=PowerLaw("coulomb", 0.0, 0.0, 0.0, 1.0, 0, "N m"),
            mass_range=(max(mass_range[0], efficiency.mass_range[0]), mass_range[1]),
            ratio_range=efficiency.ratio_range,
            kind=kind,
            efficiency=efficiency,
        )
    return FrictionModel(
        viscous=viscous_law,
        coulomb=coulomb_law,
        mass_range=mass_range,
        ratio_range=ratio_range,
        kind=kind,
    )


def _coulomb_samples(
    pairs: Sequence[tuple[MotorRecord, GearheadRecord]],
) -> list[tuple[float, float, float]]:
    """(motor mass, ratio, d_c) of every pair the catalogue can describe."""
    samples = []
    for motor, gearhead in pairs:
        try:
            samples.append((motor.mass, gearhead.ratio, pair_friction(motor, gearhead).coulomb))
        except CatalogueError:
            continue  # a pair lacking data adds no sample
    return samples


def _fit_measured(catalogue: Catalogue, measured: MeasuredFriction) -> FrictionModel:
    """Power laws in ratio alone, fitted on the measured rows (no mass dependence)."""
    ratios = [
        row.ratio if math.isfinite(row.ratio) else _measured_ratio(catalogue, measured, row)
        for row in measured.rows
    ]
    rows = measured.rows
    viscous = [(1.0, n, r.viscous) for n, r in zip(ratios, rows, strict=True)]
    coulomb = [(1.0, n, r.coulomb) for n, r in zip(ratios, rows, strict=True)]
    return FrictionModel(
        viscous=fit_power_law("viscous", "N m s/rad", viscous),
        coulomb=fit_power_law("coulomb", "N m", coulomb),
        mass_range=(0.0, math.inf),
        ratio_range=(min(ratios, default=math.nan), max(ratios, default=math.nan)),
        measured=measured,
        kind="measured",
    )


def _measured_ratio(
    catalogue: Catalogue, measured: MeasuredFriction, row: MeasuredFrictionRow
) -> float:
    """The ratio of a measured row given by part number (the catalogue's exact ratio)."""
    try:
        return catalogue.gearhead(row.gearhead_part_number).ratio
    except CatalogueError:
        raise CatalogueError(
            f"{measured.path}: row {row.line}, column 'gearhead_part_number': "
            f"no gearhead {row.gearhead_part_number} in the catalogue",
            hint="add the gearhead to a catalogue file, or give the row a ratio instead",
        ) from None
