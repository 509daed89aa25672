"""catalogues: component data (maxon motors, GP gearheads), loading, validation, fits."""

from __future__ import annotations

from catalogues.fits import LinearFit, MotorFits, fit_motors, fit_table_rows, nominal_gearhead_mass
from catalogues.friction import (
    PAPER_PAIRINGS,
    FrictionModel,
    FrictionValues,
    MeasuredFriction,
    fit_friction,
    load_measured_friction,
    pair_friction,
)
from catalogues.loading import load_catalogue, load_gearheads, load_motors
from catalogues.records import Catalogue, GearheadRecord, MotorRecord

__all__ = [
    "PAPER_PAIRINGS",
    "Catalogue",
    "FrictionModel",
    "FrictionValues",
    "GearheadRecord",
    "LinearFit",
    "MeasuredFriction",
    "MotorFits",
    "MotorRecord",
    "fit_friction",
    "fit_motors",
    "fit_table_rows",
    "load_catalogue",
    "load_gearheads",
    "load_measured_friction",
    "load_motors",
    "nominal_gearhead_mass",
    "pair_friction",
]
