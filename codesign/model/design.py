"""Design parameters gamma (motor mass and gear ratio per joint) and the parametric actuation.

`ParametricActuation` turns a continuous design into each joint's actuator parameters through the
catalogue regressions; it works on floats and on CasADi symbols alike, so the same model serves
the NLP and the checks of its solution. `actuation_from_catalogue` builds one from a catalogue in
one call, the way a session does.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from catalogues.fits import MotorFits, fit_motors, nominal_gearhead_mass
from catalogues.friction import (
    DEFAULT_FRICTION_MODEL,
    PAPER_PAIRINGS,
    FrictionModel,
    MeasuredFriction,
    fit_friction,
)
from catalogues.gearhead_mass import GEARHEAD_MASS_MODELS, fit_gearhead_mass
from catalogues.gearhead_torque import (
    DEFAULT_GEARHEAD_TORQUE_MODEL,
    ENVELOPE_QUANTILE,
    GEARHEAD_TORQUE_MODELS,
    fit_gearhead_torque,
)
from catalogues.power_law import PowerLaw
from catalogues.records import Catalogue
from codesign.errors import CatalogueError, TaskError
from codesign.model.actuation import ActuatorParameters, parametric_actuator


@dataclass(frozen=True, slots=True, eq=False)
class Design:
    """One continuous actuation design."""

    motor_mass: npt.NDArray[np.float64]
    """Motor mass per joint, kg, shape (nv,)."""
    gear_ratio: npt.NDArray[np.float64]
    """Gear ratio per joint (-), shape (nv,)."""

    @classmethod
    def uniform(cls, nv: int, motor_mass: float, gear_ratio: float) -> Design:
        """The same motor mass and ratio at every joint (the paper's 0.8 kg / 15 start)."""
        return cls(np.full(nv, float(motor_mass)), np.full(nv, float(gear_ratio)))

    @property
    def vector(self) -> npt.NDArray[np.float64]:
        """gamma = [m_1..m_n, n_1..n_n], shape (2 nv,)."""
        return np.concatenate([self.motor_mass, self.gear_ratio])

    @classmethod
    def from_vector(cls, gamma: npt.ArrayLike) -> Design:
        """Inverse of `vector`."""
        values = np.asarray(gamma, dtype=float).ravel()
        half = values.size // 2
        return cls(values[:half].copy(), values[half:].copy())


@dataclass(frozen=True, slots=True)
class DesignBounds:
    """Box bounds gamma_min <= gamma <= gamma_max, the same for every joint."""

    motor_mass: tuple[float, float] = (0.1, 1.0)
    """kg."""
    gear_ratio: tuple[float, float] = (1.0, 100.0)

    def validate(self, design: Design | None = None) -> None:
        """Raise TaskError for inverted or non-positive bounds, or a design outside them."""
        for field, (low, high) in (
            ("motor_mass", self.motor_mass),
            ("gear_ratio", self.gear_ratio),
        ):
            if not (np.isfinite(low) and np.isfinite(high) and 0.0 < low < high):
                raise TaskError(
                    f"DesignBounds.{field} [{low}, {high}] must satisfy 0 < min < max",
                    hint="swap or correct the bounds",
                )
        if design is None:
            return
        for field, values, (low, high) in (
            ("motor_mass", design.motor_mass, self.motor_mass),
            ("gear_ratio", design.gear_ratio, self.gear_ratio),
        ):
            if np.any(values < low) or np.any(values > high):
                raise TaskError(
                    f"CodesignProblem.initial_design.{field} {values.tolist()} lies outside "
                    f"[{low}, {high}]",
                    hint="move the initial design inside the bounds",
                )

    def lower(self, nv: int) -> npt.NDArray[np.float64]:
        """gamma_min, shape (2 nv,)."""
        return np.concatenate([np.full(nv, self.motor_mass[0]), np.full(nv, self.gear_ratio[0])])

    def upper(self, nv: int) -> npt.NDArray[np.float64]:
        """gamma_max, shape (2 nv,)."""
        return np.concatenate([np.full(nv, self.motor_mass[1]), np.full(nv, self.gear_ratio[1])])


@dataclass(frozen=True, slots=True, eq=False)
class ParametricActuation:
    """Actuator parameters as functions of (motor mass, gear ratio), from catalogue fits."""

    fits: MotorFits
    friction: FrictionModel
    gearhead_mass: float
    """The paper's nominal fixed gearhead mass, kg, added at each actuator anchor."""
    gearhead_mass_law: PowerLaw | None = None
    """m_g(m, n) in kg regressed on the catalogue (`catalogues.gearhead_mass`); when given it
    replaces `gearhead_mass`."""
    gearhead_torque_law: PowerLaw | None = None
    """T_int(m, n), the max |joint torque| in N m regressed on the catalogue
    (`catalogues.gearhead_torque`); None: no gearhead limit in the NLP. A field, so it is in
    repr(self) and with it in the compiled-solver cache keys (`codesign.solvers.cache`)."""

    @property
    def has_gear_loss(self) -> bool:
        """Whether the friction model carries the load-dependent gear loss (eta < 1)."""
        return self.friction.has_gear_loss

    def actuators(self, motor_mass: object, gear_ratio: object) -> list[ActuatorParameters]:
        """One `ActuatorParameters` per joint; entries may be floats or CasADi symbols."""
        return [
            parametric_actuator(
                m,
                n,
                self.fits,
                self.friction,
                self._gearhead_mass(m, n),
                self._gearhead_peak_torque(m, n),
            )
            for m, n in zip(motor_mass, gear_ratio, strict=True)  # type: ignore[call-overload]
        ]

    def _gearhead_mass(self, motor_mass: object, gear_ratio: object) -> object:
        """kg: the fitted law at (m, n), or the nominal mass."""
        if self.gearhead_mass_law is None:
            return self.gearhead_mass
        return self.gearhead_mass_law(motor_mass, gear_ratio)

    def _gearhead_peak_torque(self, motor_mass: object, gear_ratio: object) -> object:
        """N m: the fitted law at (m, n), or inf (no limit)."""
        if self.gearhead_torque_law is None:
            return math.inf
        return self.gearhead_torque_law(motor_mass, gear_ratio)

    def for_design(self, design: Design) -> list[ActuatorParameters]:
        """Numeric actuator parameters of a continuous design."""
        return self.actuators(
            [float(m) for m in design.motor_mass], [float(n) for n in design.gear_ratio]
        )

    def warnings_for(self, design: Design) -> tuple[str, ...]:
        """Where a design leaves the mass range the fits were made on."""
        return tuple(
            message for mass in design.motor_mass for message in self.fits.warnings_for(float(mass))
        )


def actuation_from_catalogue(
    catalogue: Catalogue,
    *,
    motor_families: Iterable[str] | None = None,
    voltages: Iterable[float] | None = None,
    gearhead_mass: float | None = None,
    measured_friction: MeasuredFriction | None = None,
    friction_model: str = DEFAULT_FRICTION_MODEL,
    gearhead_mass_model: str = "nominal",
    gearhead_torque_model: str = DEFAULT_GEARHEAD_TORQUE_MODEL,
    extra_pairings: Mapping[str, Sequence[str]] = PAPER_PAIRINGS,
    field_prefix: str = "",
) -> ParametricActuation:
    """The parametric actuation fitted on a catalogue's motors, as a session builds it.

    Args:
        catalogue: Where the motors and gearheads come from (`catalogues.load_catalogue()`).
        motor_families: Motor families to fit on; ``None``: every bare motor (the EC flat series).
        voltages: Nominal motor voltages in V to fit on; ``None`` keeps all.
        gearhead_mass: Fixed gearhead mass per actuator in kg; ``None``: the median mass of the
            gearheads compatible with the fitted motors (`catalogues.fits.nominal_gearhead_mass`).
        measured_friction: Measured friction replacing the catalogue-derived friction model.
        friction_model: Which catalogue-derived friction model (`catalogues.friction`
            ``FRICTION_MODELS``: "conservative", "paper" or "efficiency").
        gearhead_mass_model: "nominal" (one mass, `gearhead_mass` or the catalogue median) or
            "fitted" (m_g(m, n) regressed on the catalogue, `catalogues.gearhead_mass`).
        gearhead_torque_model: "fitted" (|n tau_m| <= T_int(m, n), an envelope 75 % of the
            catalogue's pairs reach, `catalogues.gearhead_torque`), "central" (the
            least-squares fit) or "none" (no gearhead limit in the NLP).
        extra_pairings: Motor family -> gearhead families paired beyond maxon's lists; the
            default is the paper's (EC 90 flat with GP 52 C).
        field_prefix: Put before the field names an unknown family or voltage error names
            (a session passes "<file>: catalogue.").

    Raises:
        CatalogueError: An unknown family or voltage, an unknown model, or too few motors
            (or gearheads with the fitted rating) to fit on.
    """
    families = tuple(motor_families or ()) or None  # empty means all, as in a session
    chosen_voltages = tuple(voltages or ()) or None
    catalogue.check_motor_choice(
        families,
        chosen_voltages,
        families_field=f"{field_prefix}motor_families",
        voltages_field=f"{field_prefix}voltages",
    )
    with _naming_the_choice(field_prefix, families, chosen_voltages):
        fits = fit_motors(catalogue, families, chosen_voltages)
        friction = fit_friction(
            catalogue,
            families,
            chosen_voltages,
            extra_pairings=extra_pairings,
            measured=measured_friction,
            kind=friction_model,
        )
    if gearhead_mass_model not in GEARHEAD_MASS_MODELS:
        raise CatalogueError(
            f"unknown gearhead mass model {gearhead_mass_model!r}; expected one of "
            f"{', '.join(GEARHEAD_MASS_MODELS)}",
            hint=f"set {field_prefix}gearhead_mass_model to one of them",
        )
    law = None
    if gearhead_mass_model == "fitted" and gearhead_mass is not None:
        raise CatalogueError(
            f"{field_prefix}gearhead_mass_model: 'fitted' replaces the fixed gearhead mass "
            f"{gearhead_mass:g} kg given too",
            hint="remove actuation_from_catalogue.gearhead_mass, or use gearhead_mass_model = "
            "'nominal'",
        )
    if gearhead_mass_model == "fitted":
        law = fit_gearhead_mass(catalogue, families, chosen_voltages, extra_pairings=extra_pairings)
    if gearhead_mass is None:
        with _naming_the_choice(field_prefix, families, chosen_voltages, mass=True):
            gearhead_mass = nominal_gearhead_mass(catalogue, families, chosen_voltages)
    if gearhead_torque_model not in GEARHEAD_TORQUE_MODELS:
        raise CatalogueError(
            f"unknown gearhead torque model {gearhead_torque_model!r}; expected one of "
            f"{', '.join(GEARHEAD_TORQUE_MODELS)}",
            hint=f"set {field_prefix}gearhead_torque_model to one of them",
        )
    strength = None
    if gearhead_torque_model in ("fitted", "central"):
        strength = fit_gearhead_torque(
            catalogue, families, chosen_voltages, extra_pairings=extra_pairings,
            quantile=ENVELOPE_QUANTILE if gearhead_torque_model == "fitted" else None,
        )  # fmt: skip
    return ParametricActuation(fits, friction, float(gearhead_mass), law, strength)


@contextmanager
def _naming_the_choice(
    field_prefix: str,
    families: Sequence[str] | None,
    voltages: Sequence[float] | None,
    *,
    mass: bool = False,
) -> Iterator[None]:
    """Re-raise a fit's CatalogueError naming the fields that chose its motors
    (`field_prefix` + `voltages`, `motor_families`), when they narrowed the choice."""
    try:
        yield
    except CatalogueError as error:
        keys = field_prefix.rsplit(": ", 1)[-1]  # a session's "catalogue.", without the file
        chosen = [
            f"{keys}{name} = {list(value)}"
            for name, value in (("motor_families", families), ("voltages", voltages))
            if value
        ]
        if not chosen:
            raise
        widen = f"widen or empty {keys}motor_families or {keys}voltages"
        hint = f"{widen}, or set actuation_from_catalogue.gearhead_mass (kg)" if mass else widen
        where = field_prefix.rsplit(": ", 1)[0] + ": " if ": " in field_prefix else ""
        detail = (
            "the motors chosen list no compatible gearhead with a mass, so there is no median "
            "gearhead mass to use"
            if mass
            else error.message
        )
        raise CatalogueError(f"{where}{', '.join(chosen)}: {detail}", hint=hint) from None
