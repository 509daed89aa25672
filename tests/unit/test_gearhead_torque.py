"""The fitted gearhead strength: against the catalogue rows, as an actuator field and NLP row."""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest

from catalogues.fits import fittable_motors
from catalogues.friction import PAPER_PAIRINGS, _pairs
from catalogues.gearhead_mass import FIT_MIN_MOTOR_MASS
from catalogues.gearhead_torque import ENVELOPE_QUANTILE, fit_gearhead_torque
from catalogues.records import Catalogue
from codesign.errors import CatalogueError
from codesign.model.actuation import discrete_actuator, gearhead_torque_residuals
from codesign.model.design import Design, actuation_from_catalogue
from codesign.ocp.transcription import (
    LIMIT_ROWS_LOWER,
    LIMIT_ROWS_PER_JOINT,
    LIMITS_PER_JOINT,
    limit_residuals,
    limit_rows,
)


def _rated_pairs(catalogue: Catalogue) -> list[tuple[float, float, float]]:
    """(motor kg, ratio, max intermittent torque N m) of every pair the fit should see."""
    motors = [m for m in fittable_motors(catalogue) if m.part_number]
    return [
        (motor.mass, gearhead.ratio, gearhead.intermittent_torque)
        for motor, gearhead in _pairs(catalogue, motors, PAPER_PAIRINGS)
        if motor.mass >= FIT_MIN_MOTOR_MASS and math.isfinite(gearhead.intermittent_torque)
    ]


def test_fit_reproduces_its_r_squared_on_the_catalogue_rows(catalogue) -> None:
    law = fit_gearhead_torque(catalogue, extra_pairings=PAPER_PAIRINGS, quantile=None)
    rows = np.array(_rated_pairs(catalogue))
    assert law.count == len(rows) == 556
    predicted = np.log(law(rows[:, 0], rows[:, 1]))
    observed = np.log(rows[:, 2])
    residual = np.sum((observed - predicted) ** 2)
    total = np.sum((observed - observed.mean()) ** 2)
    assert law.r_squared == pytest.approx(1.0 - residual / total, rel=1e-12)
    assert law.r_squared == pytest.approx(0.705, abs=1e-3)
    # Least squares in log space: the log residuals average to zero (an unbiased central fit).
    assert float(np.mean(observed - predicted)) == pytest.approx(0.0, abs=1e-10)
    # Bigger gearheads (bigger motors) and more stages (higher ratios) carry more.
    assert law.coefficient == pytest.approx(10.44, abs=0.01)
    assert law.mass_exponent == pytest.approx(0.350, abs=1e-3)
    assert law.ratio_exponent == pytest.approx(0.287, abs=1e-3)


def test_central_fit_at_the_shoulder_lies_under_the_gp_52_c_two_stage_rating(catalogue) -> None:
    """The `efficiency` optimum's shoulder (1.0 kg, 12.7:1) rides on a GP 52 C two-stage
    gearhead, the only family those motors take: the central law lies below its 22.5 N m there."""
    law = fit_gearhead_torque(catalogue, extra_pairings=PAPER_PAIRINGS, quantile=None)
    two_stage = catalogue.gearhead("223083")  # GP 52 C 12.25:1
    assert two_stage.intermittent_torque == 22.5
    assert law(1.0, 12.7) == pytest.approx(21.64, abs=0.01)
    assert law(1.0, 12.7) < two_stage.intermittent_torque
    assert law(0.1, 35.0) == pytest.approx(12.94, abs=0.01)


def test_envelope_is_reached_by_three_quarters_of_the_pairs(catalogue) -> None:
    """The default law: the central fit lowered until 75 % of the pairs are rated at or above
    it, so that it stays under the GP 52 C two-stage's 22.5 N m over that gearhead's whole
    ratio range on the 1 kg motors (the central fit promised 24.5 N m at 19.7:1, arm6's
    shoulder, where no part of the family reaches it)."""
    central = fit_gearhead_torque(catalogue, extra_pairings=PAPER_PAIRINGS, quantile=None)
    law = fit_gearhead_torque(catalogue, extra_pairings=PAPER_PAIRINGS)
    assert ENVELOPE_QUANTILE == 0.25
    assert (law.mass_exponent, law.ratio_exponent) == (
        central.mass_exponent,
        central.ratio_exponent,
    )
    rows = np.array(_rated_pairs(catalogue))
    reached = np.mean(rows[:, 2] >= law(rows[:, 0], rows[:, 1]) * (1 - 1e-12))
    assert reached == pytest.approx(0.75, abs=0.01)
    assert central(1.0, 19.7) == pytest.approx(24.55, abs=0.01)
    two_stage = [g for g in catalogue.gearheads if g.intermittent_torque == 22.5]
    ratios = [g.ratio for g in two_stage if g.part_number in ("223083", "223084", "223085")]
    assert ratios and all(law(1.0, n) <= 22.5 for n in (*ratios, 19.7, 26.0))
    assert law.coefficient == pytest.approx(8.67, abs=0.01)


def test_a_catalogue_without_intermittent_torques_is_an_error_naming_the_key(catalogue) -> None:
    unrated = dataclasses.replace(
        catalogue,
        gearheads=tuple(
            dataclasses.replace(g, intermittent_torque=math.nan) for g in catalogue.gearheads
        ),
    )
    with pytest.raises(CatalogueError, match="max intermittent torque") as caught:
        actuation_from_catalogue(unrated)
    assert "gearhead_torque_model = 'none'" in (caught.value.hint or "")
    assert (
        actuation_from_catalogue(unrated, gearhead_torque_model="none").gearhead_torque_law is None
    )
    with pytest.raises(CatalogueError, match="unknown gearhead torque model"):
        actuation_from_catalogue(catalogue, gearhead_torque_model="strong")


def test_the_strength_is_a_design_expression_and_discrete_parts_have_none(catalogue) -> None:
    fitted = actuation_from_catalogue(catalogue)  # the default: fitted
    unlimited = actuation_from_catalogue(catalogue, gearhead_torque_model="none")
    assert fitted.gearhead_torque_law is not None
    assert repr(fitted) != repr(unlimited)  # the solver caches key on repr(actuation)
    m, n = ca.SX.sym("m"), ca.SX.sym("n")
    (symbolic,) = fitted.actuators([m], [n])
    assert ca.depends_on(symbolic.gearhead_peak_torque, ca.vertcat(m, n))
    light, heavy = fitted.for_design(Design(np.array([0.1, 1.0]), np.array([12.7, 12.7])))
    assert light.gearhead_peak_torque < heavy.gearhead_peak_torque
    assert heavy.gearhead_peak_torque == pytest.approx(17.97, abs=0.01)  # the envelope
    assert all(
        math.isinf(a.gearhead_peak_torque)
        for a in unlimited.for_design(Design.uniform(2, 0.5, 9.0))
    )
    part = discrete_actuator(catalogue.motor("597974"), catalogue.gearhead("223083"))
    assert math.isinf(part.gearhead_peak_torque)  # its ratings enter as DriveRatings


def test_the_limit_row_and_residuals_read_the_joint_torque(catalogue) -> None:
    (actuator,) = actuation_from_catalogue(catalogue).for_design(Design.uniform(1, 1.0, 12.7))
    strength = float(actuator.gearhead_peak_torque)
    tau_m = 1.1 * strength / 12.7  # 10 % over the strength at the joint
    rows = limit_rows(actuator, 0.0, tau_m)
    assert len(rows) == LIMIT_ROWS_PER_JOINT == len(LIMIT_ROWS_LOWER)
    assert float(rows[-1]) == pytest.approx(1.1)
    upper, lower = gearhead_torque_residuals(actuator, tau_m)
    assert upper == pytest.approx(0.1 * strength) and lower < 0.0
    residuals = limit_residuals(actuator, 0.0, -tau_m)
    assert len(residuals) == LIMITS_PER_JOINT
    assert residuals[-1] == pytest.approx(0.1 * strength)
    part = discrete_actuator(catalogue.motor("597974"), catalogue.gearhead("223083"))
    assert float(limit_rows(part, 0.0, 100.0)[-1]) == 0.0
    assert max(gearhead_torque_residuals(part, 100.0)) == -math.inf
