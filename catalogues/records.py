"""Catalogue records (one frozen dataclass per motor or gearhead row, SI units) and `Catalogue`.

The CSV files carry maxon's units in their column names (mNm, gcm2, g, rpm, mA, pct); the loader
converts every value to SI before it builds a record, so nothing downstream sees a catalogue unit.
A value the source does not give is ``NaN`` (floats) or ``None`` (stage count); which values a
row must have is documented in ``catalogues/FORMAT.md``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TypeVar

from catalogues.errors import CatalogueError
from catalogues.families import expand_families, group_names, in_group, is_group

_T = TypeVar("_T")

ACTUATION_FIELDS: tuple[str, ...] = (
    "mass",
    "rotor_inertia",
    "motor_constant",
    "nominal_power",
    "nominal_torque",
    "stall_torque",
)
"""Motor fields the actuation model needs; a motor lacking any of them cannot be selected."""


@dataclass(frozen=True, slots=True)
class MotorRecord:
    """One motor winding from a catalogue file (SI units; ``NaN`` = not given by the source)."""

    part_number: str
    """Manufacturer part number; ``""`` when the source does not resolve it."""
    name: str
    family: str
    """Motor series, e.g. ``"EC 90 flat"``."""
    variant: str
    voltage: float
    """Nominal voltage in V."""
    mass: float
    """Catalogue weight in kg (includes the electronics for integrated-electronics motors)."""
    rotor_inertia: float
    """Rotor inertia in kg m^2."""
    torque_constant: float
    """Torque constant K_t in N m/A."""
    terminal_resistance: float
    """Phase-to-phase terminal resistance in ohm."""
    motor_constant: float
    """Motor constant K_m = K_t / sqrt(R) in N m/sqrt(W)."""
    nominal_torque: float
    """Max continuous torque at nominal voltage in N m."""
    stall_torque: float
    """Stall torque in N m."""
    nominal_power: float
    """maxon's assigned power rating in W (the figure in the product title)."""
    no_load_current: float
    """No-load current in A."""
    no_load_speed: float
    """No-load speed in rad/s."""
    max_speed: float
    """Maximum permissible speed in rad/s."""
    integrated_electronics: bool
    """True when the motor carries its own controller (left out of bare-motor regressions)."""
    source: str
    """Where the row's values come from."""
    source_kind: str = ""
    """How much to trust the source, e.g. ``"official maxon product page ..."``."""
    winding: str = ""
    """Rows sharing a non-empty key repeat one winding (bearing, sensor or sterilisable variants
    of one family, voltage, K_t and R); regressions count such rows once
    (`catalogues.fits.distinct_windings`). ``""``: the row is its own winding."""
    thermal_resistance_winding_housing: float = math.nan
    """R_th1, winding to housing, K/W."""
    thermal_resistance_housing_ambient: float = math.nan
    """R_th2, housing to ambient (motor mounted in free air), K/W."""
    thermal_time_constant_winding: float = math.nan
    """tau_w, s (maxon: the winding's heat capacity times R_th1)."""
    thermal_time_constant_motor: float = math.nan
    """tau_s, s (maxon: the housing's heat capacity times R_th2)."""
    max_winding_temperature: float = math.nan
    """Maximum permissible winding temperature, degrees Celsius."""

    @property
    def missing_fields(self) -> tuple[str, ...]:
        """Names of the actuation-model fields (`ACTUATION_FIELDS`) that are NaN."""
        return tuple(name for name in ACTUATION_FIELDS if math.isnan(getattr(self, name)))

    @property
    def selectable(self) -> bool:
        """Whether the motor can be offered as a part: it has a part number and full data."""
        return bool(self.part_number) and not self.missing_fields

    @property
    def label(self) -> str:
        """Short human-readable label, e.g. ``"EC 90 flat 500267 (48 V)"``."""
        number = self.part_number or "(no part number)"
        volts = "" if math.isnan(self.voltage) else f" ({self.voltage:g} V)"
        return f"{self.family} {number}{volts}"


@dataclass(frozen=True, slots=True)
class GearheadRecord:
    """One gearhead from a catalogue file (SI units; ``NaN`` = not given by the source)."""

    part_number: str
    name: str
    family: str
    """Gearhead series, e.g. ``"GP 52 C"``."""
    ratio: float
    """Exact reduction ratio (from maxon's fraction when the file gives it), >= 1."""
    ratio_nominal: float
    """Rounded ratio as printed in the catalogue."""
    stages: int | None
    """Number of reduction stages; ``None`` when the source omits it."""
    mass: float
    """Weight in kg."""
    inertia: float
    """Mass inertia referred to the input (motor) side, in kg m^2."""
    continuous_torque: float
    """Max continuous output torque in N m."""
    intermittent_torque: float
    """Max intermittent output torque in N m."""
    max_efficiency: float
    """Max efficiency (0-1], valid at max continuous torque."""
    max_input_speed_continuous: float
    """Max continuous input speed in rad/s."""
    max_input_speed_intermittent: float
    """Max intermittent input speed in rad/s."""
    compatible_motors: tuple[str, ...]
    """Part numbers of motors the source lists as combinable with this gearhead."""
    source: str
    source_kind: str = ""

    @property
    def label(self) -> str:
        """Short human-readable label, e.g. ``"GP 52 C 223084 (15.17:1)"``."""
        return f"{self.family} {self.part_number} ({self.ratio:.4g}:1)"


def _matches(value: str, wanted: Iterable[str] | None) -> bool:
    return wanted is None or value.casefold() in {item.casefold() for item in wanted}


def _family_matches(family: str, wanted: Iterable[str] | None) -> bool:
    """`family` is named in `wanted` or belongs to a group named there (None: every family)."""
    if wanted is None:
        return True
    return any(
        family.casefold() == name.casefold() or (is_group(name) and in_group(family, name))
        for name in wanted
    )


def _voltage_matches(voltage: float, wanted: Iterable[float] | None) -> bool:
    return wanted is None or any(math.isclose(voltage, float(v), abs_tol=1e-9) for v in wanted)


@dataclass(frozen=True, slots=True)
class Catalogue:
    """Motors and gearheads available to the designer.

    Compatibility is maxon's combination data: the gearhead column
    ``compatible_ec_flat_motors_in_source`` and the pairs of a compatibility file
    (`compatible_pairs`). A motor neither lists gets none from `gearheads_for`: in the bundled
    data that is every EC 90 flat (maxon lists no gearhead for it) and every configurable motor
    (DCX, DC-max, ECX SPEED: maxon pairs them only with GPX gearheads, not in the GP file). Pair
    such motors explicitly with `gearheads_in_families`, as the paper did with GP 52 C for the
    EC 90 flat.

    Motor families may be named by family or by group (`catalogues.families`). Where no family is
    named (``None``), `default_families` apply.
    """

    motors: tuple[MotorRecord, ...]
    gearheads: tuple[GearheadRecord, ...]
    compatible_pairs: frozenset[tuple[str, str]] = frozenset()
    """(motor part number, gearhead part number) pairs from compatibility files."""
    default_families: tuple[str, ...] | None = None
    """Families meant when none are named; ``None``: every family. The bundled catalogue sets
    the EC flat file's families (and a user file's), so the full maxon range is used only when
    a session or command names its families."""
    _motor_index: dict[str, MotorRecord] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )
    _gearhead_index: dict[str, tuple[GearheadRecord, ...]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        """Index motors by part number and gearheads by the motors they fit (660 motors by 887
        gearheads are looked up many times by selection and the reach check)."""
        for motor in self.motors:
            if motor.part_number:
                self._motor_index.setdefault(motor.part_number, motor)
        listed: dict[str, set[str]] = {}
        for motor_number, gearhead_number in self.compatible_pairs:
            listed.setdefault(motor_number, set()).add(gearhead_number)
        for gearhead in self.gearheads:
            for motor_number in gearhead.compatible_motors:
                listed.setdefault(motor_number, set()).add(gearhead.part_number)
        position = {g.part_number: index for index, g in enumerate(self.gearheads)}
        for motor_number, numbers in listed.items():
            known = sorted(position[n] for n in numbers if n in position)
            self._gearhead_index[motor_number] = tuple(self.gearheads[i] for i in known)

    @property
    def motor_families(self) -> tuple[str, ...]:
        """Motor family names, in file order."""
        return tuple(dict.fromkeys(motor.family for motor in self.motors))

    @property
    def gearhead_families(self) -> tuple[str, ...]:
        """Gearhead family names, in file order."""
        return tuple(dict.fromkeys(gearhead.family for gearhead in self.gearheads))

    def filter_motors(
        self,
        families: Iterable[str] | None = None,
        voltages: Iterable[float] | None = None,
        bare_only: bool = True,
        *,
        selectable_only: bool = False,
    ) -> tuple[MotorRecord, ...]:
        """Motors of the given families (case-insensitive) and nominal voltages in V.

        Args:
            families: Family or group names to keep; ``None`` keeps the `default_families`.
            voltages: Nominal voltages to keep; ``None`` keeps all (also those without one).
            bare_only: Leave out motors with integrated electronics.
            selectable_only: Keep only motors with a part number and full actuation data.
        """
        families, voltages = _frozen(families), _frozen(voltages)
        if families is None:
            families = self.default_families
        # Decided once per family, not per row: 660 rows share a few dozen family names.
        kept = {f for f in {m.family for m in self.motors} if _family_matches(f, families)}
        return tuple(
            motor
            for motor in self.motors
            if motor.family in kept
            and _voltage_matches(motor.voltage, voltages)
            and not (bare_only and motor.integrated_electronics)
            and not (selectable_only and not motor.selectable)
        )

    def check_motor_choice(
        self,
        families: Iterable[str] | None,
        voltages: Iterable[float] | None,
        *,
        families_field: str = "families",
        voltages_field: str = "voltages",
    ) -> None:
        """Raise unless every family is in the catalogue and every voltage in those families.

        Args:
            families: Motor family or group names (case-insensitive); ``None`` means the
                `default_families`.
            voltages: Nominal voltages in V; ``None`` means all.
            families_field: Where the families were given, for the message (a session key or
                a CLI option).
            voltages_field: Where the voltages were given.

        Raises:
            CatalogueError: Naming the field, the unknown value and the values there are.
        """
        families, voltages = _frozen(families), _frozen(voltages)
        for name in families or ():
            try:
                expand_families([name], self.motor_families)
            except CatalogueError as error:
                hint = error.hint
                if not is_group(name):
                    listed = self.motor_families
                    shown = ", ".join(listed[:12]) + (", ..." if len(listed) > 12 else "")
                    hint = (
                        f"the catalogue has {shown} ({len(listed)} families; "
                        "`codesign-tui catalogue families` lists them), or give a group: "
                        f"{', '.join(group_names())}"
                    )
                raise CatalogueError(f"{families_field}: {error.message}", hint=hint) from None
        chosen = self.filter_motors(families, None, bare_only=False)
        offered = sorted({m.voltage for m in chosen if math.isfinite(m.voltage)})
        missing = [v for v in voltages or () if not _voltage_matches(float(v), offered)]
        if missing:
            scope, offer = (
                ("the chosen families", "offer") if families else ("the catalogue", "offers")
            )
            raise CatalogueError(
                f"{voltages_field}: no motor of {scope} has a nominal voltage of "
                f"{', '.join(f'{float(v):g}' for v in missing)} V",
                hint=f"{scope} {offer} {', '.join(f'{v:g}' for v in offered)} V",
            )

    def motor(self, part_number: str) -> MotorRecord:
        """The motor with this part number. Raises `CatalogueError` when there is none."""
        if part_number and part_number in self._motor_index:
            return self._motor_index[part_number]
        raise CatalogueError(
            f"no motor with part number '{part_number}' in the catalogue",
            hint="list the motors with `codesign-tui catalogue list motors`",
        )

    def gearhead(self, part_number: str) -> GearheadRecord:
        """The gearhead with this part number. Raises `CatalogueError` when there is none."""
        for gearhead in self.gearheads:
            if gearhead.part_number == part_number:
                return gearhead
        raise CatalogueError(
            f"no gearhead with part number '{part_number}' in the catalogue",
            hint="list the gearheads with `codesign-tui catalogue list gearheads`",
        )

    def gearheads_for(self, motor_part_number: str) -> tuple[GearheadRecord, ...]:
        """Gearheads the source lists as compatible with the motor (may be empty), in file order.

        A gearhead counts when its compatibility column lists the motor or a compatibility file
        pairs the two.
        """
        self.motor(motor_part_number)
        return self._gearhead_index.get(motor_part_number, ())

    def gearheads_in_families(self, families: Iterable[str]) -> tuple[GearheadRecord, ...]:
        """All gearheads of the given families (case-insensitive), e.g. ``["GP 52 C"]``."""
        wanted = {family.casefold() for family in families}
        return tuple(g for g in self.gearheads if g.family.casefold() in wanted)


def _frozen(items: Iterable[_T] | None) -> tuple[_T, ...] | None:
    """Materialise an iterable once so it can be tested repeatedly (None stays None)."""
    return None if items is None else tuple(items)
