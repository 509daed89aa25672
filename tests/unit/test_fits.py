"""Linear regressions of motor parameters on mass, checked against numpy.polyfit."""

from __future__ import annotations

import math
import statistics

import casadi as ca
import numpy as np
import pytest

from catalogues.fits import (
    FIT_TABLE_HEADER,
    MotorFits,
    fit_motors,
    fit_table_rows,
    fittable_motors,
    nominal_gearhead_mass,
)
from catalogues.records import Catalogue
from codesign.errors import CatalogueError

FIELDS = ("rotor_inertia", "motor_constant", "nominal_power", "nominal_torque", "stall_torque")


@pytest.fixture(scope="module")
def fits(catalogue: Catalogue) -> MotorFits:
    return fit_motors(catalogue)


@pytest.mark.parametrize("field", FIELDS)
def test_fit_matches_polyfit_on_the_same_rows(
    catalogue: Catalogue, fits: MotorFits, field: str
) -> None:
    rows = [
        (m.mass, getattr(m, field))
        for m in catalogue.motors
        if not m.winding  # the default fit is on the EC flat file's rows
        and not m.integrated_electronics
        and math.isfinite(m.mass)
        and math.isfinite(getattr(m, field))
    ]
    masses, values = np.array(rows).T
    slope, intercept = np.polyfit(masses, values, 1)
    fit = getattr(fits, field)
    assert fit.slope == pytest.approx(slope, rel=1e-9)
    assert fit.intercept == pytest.approx(intercept, rel=1e-9, abs=1e-15)
    assert fit.count == len(rows)
    assert 0.0 <= fit.r_squared <= 1.0
    assert fit.r_squared == pytest.approx(np.corrcoef(masses, values)[0, 1] ** 2, rel=1e-9)
    assert (fit.mass_min, fit.mass_max) == (masses.min(), masses.max())


def test_bundled_fit_table(fits: MotorFits) -> None:
    """The numbers the CLI prints for the bundled data (EC flat, bare, all voltages)."""
    assert [fit.count for fit in fits.fits] == [25, 26, 25, 25, 24]
    assert fits.motor_constant.r_squared > 0.99
    assert fits.rotor_inertia.r_squared > 0.95
    assert fits.stall_torque.r_squared > 0.95
    assert fits.nominal_power.r_squared < 0.8  # thermal limits fit poorly, as the paper notes
    assert fits.mass_range == (0.003, 0.98)
    rows = fit_table_rows(fits)
    assert len(rows) == 5 and all(len(row) == len(FIT_TABLE_HEADER) for row in rows)
    assert rows[1][0] == "motor_constant" and rows[1][-1] == "N m/sqrt(W)"


@pytest.mark.parametrize(
    ("part_number", "field", "tolerance"),
    [
        # EC 90 flat 500267, 0.98 kg: K_m 0.2505 vs 0.2514, stall 13.26 vs 13.1 N m,
        # inertia 4.88e-4 vs 5.06e-4 kg m^2; nominal torque 1.115 vs 0.964 N m (+16 %),
        # nominal power 362 vs 260 W (+39 %).
        ("500267", "motor_constant", 0.01),
        ("500267", "stall_torque", 0.02),
        ("500267", "rotor_inertia", 0.05),
        ("500267", "nominal_torque", 0.20),
        ("500267", "nominal_power", 0.40),
        # EC 45 flat 397172, 0.14 kg: K_m 0.0393 vs 0.0473 (-17 %), stall 1.17 vs 1.46 N m (-20 %).
        ("397172", "motor_constant", 0.20),
        ("397172", "stall_torque", 0.25),
        ("397172", "nominal_torque", 0.05),
    ],
)
def test_predictions_against_catalogue_rows(
    catalogue: Catalogue, fits: MotorFits, part_number: str, field: str, tolerance: float
) -> None:
    motor = catalogue.motor(part_number)
    predicted = getattr(fits, field)(motor.mass)
    assert predicted == pytest.approx(getattr(motor, field), rel=tolerance)


def test_fit_evaluates_floats_arrays_and_casadi(fits: MotorFits) -> None:
    fit = fits.motor_constant
    masses = np.array([0.15, 0.5, 0.98])
    np.testing.assert_allclose(fit(masses), [fit(m) for m in masses], rtol=1e-15)
    mass = ca.SX.sym("m")
    function = ca.Function("km", [mass], [fit(mass)])
    assert float(function(0.5)) == pytest.approx(fit(0.5), rel=1e-15)
    assert float(fit(ca.MX(0.5))) == pytest.approx(fit(0.5), rel=1e-15)


def test_warnings(fits: MotorFits) -> None:
    assert fits.warnings_for(0.5) == ()
    out_of_range = fits.warnings_for(1.5)
    assert len(out_of_range) == 1 and "outside the fitted range" in out_of_range[0]
    tiny = fits.warnings_for(0.05)  # linear fits give negative inertia and stall torque here
    assert any("rotor_inertia" in message for message in tiny)
    assert any("stall_torque" in message for message in tiny)
    assert fits.rotor_inertia.zero_mass == pytest.approx(0.085, abs=0.001)


def test_families_voltages_and_official_only(catalogue: Catalogue) -> None:
    large = fit_motors(catalogue, families=["EC 90 flat", "EC 60 flat", "EC 45 flat"])
    assert large.mass_range == (0.075, 0.98)
    volts24 = fit_motors(catalogue, voltages=[24])
    assert all(m.voltage == 24 for m in fittable_motors(catalogue, voltages=[24]))
    assert volts24.motor_constant.count < large.motor_constant.count
    official = fit_motors(catalogue, official_only=True)
    assert [fit.count for fit in official.fits] == [22] * 5
    with pytest.raises(CatalogueError, match="cannot fit"):
        fit_motors(catalogue, families=["EC 9.2 flat"])


def test_nominal_gearhead_mass(catalogue: Catalogue) -> None:
    numbers = {m.part_number for m in fittable_motors(catalogue)}
    compatible = [g.mass for g in catalogue.gearheads if numbers & set(g.compatible_motors)]
    assert nominal_gearhead_mass(catalogue) == statistics.median(compatible) == 0.19
    assert nominal_gearhead_mass(catalogue, gearhead_families=["GP 52 C"], stages=2) == 0.62
    with pytest.raises(CatalogueError):
        nominal_gearhead_mass(catalogue, gearhead_families=["GP 52 C"], stages=9)
