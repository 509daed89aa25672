"""The session's catalogue: its parts (bundled files plus the user's), the actuation fitted on
them as the session chooses, and the motor mass below which a fit turns non-positive."""

from __future__ import annotations

import numpy as np

from catalogues.fits import MotorFits
from catalogues.friction import FrictionModel, load_measured_friction
from catalogues.loading import load_catalogue
from catalogues.records import Catalogue
from codesign.errors import TaskError
from codesign.model.design import DesignBounds, ParametricActuation, actuation_from_catalogue
from sessions.engine_names import in_session_terms
from sessions.spec import SessionSpec


def session_parts(spec: SessionSpec) -> Catalogue:
    """The session's catalogue parts: the bundled files plus its `catalogue.extra_files`.

    Raises:
        CatalogueError: A file is missing or malformed (the message names it).
    """
    return load_catalogue(extra_files=[ref.path for ref in spec.catalogue.extra_files])


def session_catalogue(spec: SessionSpec) -> tuple[Catalogue, ParametricActuation]:
    """The catalogue (bundled plus the user's files) and the actuation fitted on it, as the
    session chooses (families, voltages, gearhead mass, measured friction)."""
    catalogue = session_parts(spec)
    where = f"{spec.source}: " if spec.source is not None else ""
    measured = (
        load_measured_friction(spec.catalogue.friction_file.path)
        if spec.catalogue.friction_file is not None
        else None
    )
    with in_session_terms():
        actuation = _session_actuation(spec, catalogue, measured, where)
    catalogue.check_motor_choice(
        spec.catalogue.selected_families or None,
        spec.catalogue.voltages or None,
        families_field=f"{where}catalogue.selection_families",
        voltages_field=f"{where}catalogue.voltages",
    )
    return catalogue, actuation


def _session_actuation(
    spec: SessionSpec, catalogue: Catalogue, measured: FrictionModel | None, where: str
) -> ParametricActuation:
    return actuation_from_catalogue(
        catalogue,
        motor_families=spec.catalogue.motor_families,
        voltages=spec.catalogue.voltages,
        gearhead_mass=spec.design.gearhead_mass,
        measured_friction=measured,
        friction_model=spec.catalogue.friction_model,
        gearhead_mass_model=spec.catalogue.gearhead_mass_model,
        gearhead_torque_model=spec.catalogue.gearhead_torque_model,
        field_prefix=f"{where}catalogue.",
    )


def fit_floor(fits: MotorFits) -> float:
    """The motor mass, kg, at or below which a catalogue fit turns non-positive (0: none)."""
    return max(
        (fit.zero_mass for fit in fits.fits if fit.slope > 0.0 and np.isfinite(fit.zero_mass)),
        default=0.0,
    )


def check_fits_cover(floor: float, bounds: DesignBounds) -> None:
    """Refuse motor masses where a linear fit turns non-positive (negative inertia etc.)."""
    if bounds.motor_mass[0] <= floor:
        raise TaskError(
            f"design.motor_mass_bounds min {bounds.motor_mass[0]} kg is at or below "
            f"{floor:.4g} kg, where a catalogue fit turns non-positive",
            hint=f"raise the lower bound above {floor:.4g} kg",
        )


_FLOORS: dict[object, float] = {}
"""`session_fit_floor` per catalogue choice (fitting takes 50-80 ms; a form checks per key)."""


def session_fit_floor(spec: SessionSpec) -> float:
    """`fit_floor` of the actuation `spec` fits, kept per catalogue choice.

    Raises:
        CodesignError: The catalogue cannot be loaded or fitted.
    """
    key = (spec.source, spec.catalogue, spec.design.gearhead_mass)
    if key not in _FLOORS:
        if len(_FLOORS) > 16:
            _FLOORS.clear()
        _FLOORS[key] = fit_floor(session_catalogue(spec)[1].fits)
    return _FLOORS[key]
