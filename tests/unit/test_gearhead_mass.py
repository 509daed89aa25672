"""The fitted gearhead mass: against the catalogue rows, smooth in the design, and its key."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from catalogues.fits import fittable_motors
from catalogues.friction import PAPER_PAIRINGS, _pairs
from catalogues.gearhead_mass import fit_gearhead_mass
from catalogues.loading import load_catalogue
from codesign.errors import CatalogueError
from codesign.model.design import Design, actuation_from_catalogue


def test_fit_follows_the_catalogue() -> None:
    catalogue = load_catalogue()
    law = fit_gearhead_mass(catalogue, extra_pairings=PAPER_PAIRINGS)
    assert law.r_squared > 0.75 and law.count > 500
    assert law.mass_exponent > 0.0 and law.ratio_exponent > 0.0  # bigger, more stages: heavier
    motors = [m for m in fittable_motors(catalogue) if m.part_number]
    pairs = _pairs(catalogue, motors, PAPER_PAIRINGS)
    for low, high in ((0.1, 0.5), (0.5, 1.0)):  # unbiased at both ends of the design range
        ratios = [law(m.mass, g.ratio) / g.mass for m, g in pairs if low <= m.mass < high]
        assert 0.9 < float(np.median(ratios)) < 1.1, (low, high)
    # GP 52 C 15.17:1 (0.62 kg) on the paper's EC 90 flat (0.98 kg): within the scatter.
    assert law(0.98, 91 / 6) == pytest.approx(catalogue.gearhead("223084").mass, rel=0.35)


def test_fitted_model_makes_the_gearhead_mass_a_design_expression() -> None:
    catalogue = load_catalogue()
    fitted = actuation_from_catalogue(catalogue, gearhead_mass_model="fitted")
    nominal = actuation_from_catalogue(catalogue)
    m, n = ca.SX.sym("m"), ca.SX.sym("n")
    (symbolic,) = fitted.actuators([m], [n])
    assert ca.depends_on(symbolic.gearhead_mass, ca.vertcat(m, n))
    light, heavy = fitted.for_design(Design(np.array([0.1, 1.0]), np.array([10.0, 10.0])))
    assert light.gearhead_mass < heavy.gearhead_mass
    assert {a.gearhead_mass for a in nominal.for_design(Design.uniform(2, 0.5, 9.0))} == {
        nominal.gearhead_mass
    }


def test_fitted_and_a_fixed_mass_exclude_each_other() -> None:
    with pytest.raises(CatalogueError, match="gearhead_mass_model: 'fitted' replaces"):
        actuation_from_catalogue(load_catalogue(), gearhead_mass=0.2, gearhead_mass_model="fitted")
    with pytest.raises(CatalogueError, match="unknown gearhead mass model"):
        actuation_from_catalogue(load_catalogue(), gearhead_mass_model="heavy")
