"""The friction models: the efficiency regression, the load-dependent gear loss, `paper`'s form.

Numbers are checked against the catalogue rows, against hand formulas (tau/eta driving, tau eta
back-driven) and, for the torques the optimiser sees, against `pin.rnea` through the numeric
evaluation.
"""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from catalogues.fits import fit_motors, fittable_motors, nominal_gearhead_mass
from catalogues.friction import (
    PAPER_PAIRINGS,
    FrictionModel,
    _pairs,
    fit_friction,
    load_measured_friction,
)
from catalogues.friction_table import friction_table_rows
from catalogues.gear_efficiency import MASS_R2_GAIN, fit_gear_efficiency
from catalogues.records import Catalogue
from codesign.errors import CatalogueError
from codesign.model.actuation import (
    discrete_actuator,
    gear_output_drive,
    gear_output_drive_slope,
    has_gear_loss,
)
from codesign.model.design import Design, ParametricActuation
from codesign.model.robot import RobotModel
from codesign.ocp.evaluation import joint_drive_torques
from codesign.ocp.transcription import Transcription, drive_torques


@pytest.fixture(scope="module")
def efficiency(catalogue: Catalogue) -> FrictionModel:
    return fit_friction(catalogue, extra_pairings=PAPER_PAIRINGS, kind="efficiency")


def test_efficiency_law_fits_the_catalogue_and_stays_physical(
    catalogue: Catalogue, efficiency: FrictionModel
) -> None:
    law = efficiency.efficiency
    assert law is not None and efficiency.has_gear_loss
    # The mass term is kept because the data demands it (bigger gearheads lose less per stage).
    assert law.mass_exponent < 0.0
    assert law.r_squared >= law.r_squared_ratio_only + MASS_R2_GAIN
    assert law.r_squared > 0.85 and law.r_squared_ratio_only > 0.6
    masses, ratios = np.meshgrid(np.linspace(0.1, 1.0, 7), np.linspace(1.0, 100.0, 9))
    eta = law(masses, ratios)
    assert np.all(eta[0] == 1.0)  # no reduction, no gear loss
    assert np.all((eta > 0.5) & (eta <= 1.0))
    assert np.all(np.diff(eta, axis=0) < 0.0)  # more reduction, more loss
    # Against the rows: the paper's EC 90 flat + GP 52 C 15.17:1 (83 %) and a GP 42 C 26:1.
    assert law(0.98, 91 / 6) == pytest.approx(0.83, abs=0.03)
    motors = [m for m in fittable_motors(catalogue) if m.part_number]
    pairs = _pairs(catalogue, motors, PAPER_PAIRINGS)
    errors = [abs(law(m.mass, g.ratio) - g.max_efficiency) for m, g in pairs]
    assert float(np.median(errors)) < 0.03


def test_ratio_alone_when_mass_adds_nothing() -> None:
    samples = [(m, n, n**-0.08) for m in (0.1, 0.5, 1.0) for n in (4.0, 15.0, 60.0)]
    law = fit_gear_efficiency(samples)
    assert law.mass_exponent == 0.0
    assert law.loss_exponent == pytest.approx(0.08)
    assert law.r_squared == pytest.approx(1.0)
    with pytest.raises(CatalogueError, match="gear efficiency"):
        fit_gear_efficiency([(0.5, 1.0, 1.0)])


def test_paper_model_depends_on_the_ratio_alone(catalogue: Catalogue) -> None:
    paper = fit_friction(catalogue, extra_pairings=PAPER_PAIRINGS, kind="paper")
    assert paper.viscous.mass_exponent == 0.0 and paper.coulomb.mass_exponent == 0.0
    assert paper.coulomb.ratio_exponent < 0.0 and not paper.has_gear_loss
    assert paper.coulomb_friction(0.1, 15.0) == paper.coulomb_friction(1.0, 15.0)
    pair = paper.for_pair(catalogue.motor("500267"), catalogue.gearhead("223084"))
    assert pair.coulomb == pytest.approx(paper.coulomb_friction(1.0, 91 / 6))


def test_unknown_model_is_refused(catalogue: Catalogue) -> None:
    with pytest.raises(CatalogueError, match="unknown friction model 'lossless'"):
        fit_friction(catalogue, kind="lossless")


def test_efficiency_pair_uses_the_row(catalogue: Catalogue, efficiency: FrictionModel) -> None:
    motor, gearhead = catalogue.motor("500267"), catalogue.gearhead("223084")
    values = efficiency.for_pair(motor, gearhead)
    assert values.efficiency == gearhead.max_efficiency == 0.83
    assert values.coulomb == 0.0
    assert values.viscous == pytest.approx(
        motor.torque_constant * motor.no_load_current / motor.no_load_speed
    )
    actuator = discrete_actuator(motor, gearhead, efficiency)
    assert actuator.gear_efficiency == 0.83 and has_gear_loss([actuator])
    assert not has_gear_loss([discrete_actuator(motor, gearhead)])


def test_gear_loss_follows_the_direction_of_power(
    catalogue: Catalogue, efficiency: FrictionModel
) -> None:
    actuator = discrete_actuator(
        catalogue.motor("500267"), catalogue.gearhead("223084"), efficiency
    )
    eta, smoothing = 0.83, 1.0
    # Far from the smoothing: tau / eta driving, tau eta back-driven, whatever the signs.
    for torque, speed in ((2.0, 50.0), (-2.0, -50.0)):
        assert gear_output_drive(actuator, torque, speed, smoothing) == pytest.approx(
            torque / eta, rel=1e-3
        )
    for torque, speed in ((2.0, -50.0), (-2.0, 50.0)):
        assert gear_output_drive(actuator, torque, speed, smoothing) == pytest.approx(
            torque * eta, rel=1e-3
        )
    # Never creates energy: the gear input's power is at least the output's when driving, and
    # what comes back is less than what the load gives.
    torques, speeds = np.meshgrid(np.linspace(-3, 3, 41), np.linspace(-40, 40, 41))
    drive = gear_output_drive(actuator, torques, speeds, smoothing)
    assert np.all(speeds * (drive - torques) >= -1e-12)
    # The slope used by the simulation's Newton step is the derivative.
    step = 1e-6
    numeric = (
        gear_output_drive(actuator, torques + step, speeds, smoothing)
        - gear_output_drive(actuator, torques - step, speeds, smoothing)
    ) / (2 * step)
    assert np.allclose(gear_output_drive_slope(actuator, torques, speeds, smoothing), numeric)


def test_transcription_torques_match_pinocchio_with_gear_loss(
    arm3: RobotModel, catalogue: Catalogue, efficiency: FrictionModel
) -> None:
    """The CasADi drive torques (both transcriptions use them) against pin.rnea's numbers."""
    actuation = ParametricActuation(
        fit_motors(catalogue), efficiency, nominal_gearhead_mass(catalogue)
    )
    actuators = actuation.for_design(Design(np.array([0.3, 1.0, 0.1]), np.array([5.0, 12.0, 40.0])))
    n, rng = arm3.nv, np.random.default_rng(3)
    q_sym, v_sym, a_sym = (ca.SX.sym(name, n) for name in "qva")
    symbolic = drive_torques(
        arm3, Transcription(), q_sym, v_sym, a_sym, actuators, ca.SX(0.25), gear_loss=True
    )
    function = ca.Function("drive", [q_sym, v_sym, a_sym], [symbolic])
    q, v, a = (rng.uniform(-1.5, 1.5, (20, n)) for _ in range(3))
    numeric = joint_drive_torques(arm3, actuators, 0.25, q, v, a, 1.0)
    lossless = joint_drive_torques(
        arm3,
        ParametricActuation(
            fit_motors(catalogue), fit_friction(catalogue, kind="conservative"), 0.19
        ).for_design(Design(np.array([0.3, 1.0, 0.1]), np.array([5.0, 12.0, 40.0]))),
        0.25,
        q,
        v,
        a,
        1.0,
    )
    for k in range(20):
        assert np.allclose(np.asarray(function(q[k], v[k], a[k])).ravel(), numeric[k], atol=1e-10)
    assert not np.allclose(numeric, lossless, atol=1e-3)


def test_fit_table_shows_every_model(catalogue: Catalogue) -> None:
    rows = friction_table_rows(catalogue)
    models = {row[0] for row in rows}
    assert models == {"conservative", "paper", "efficiency"}
    eta = [row for row in rows if row[1].startswith("eta (")]
    assert len(eta) == 1 and float(eta[0][3]) > 0.85


def test_measured_friction_overrides_every_model(catalogue: Catalogue) -> None:
    path = Path(__file__).resolve().parents[1] / "data" / "catalogues" / "measured_friction.csv"
    measured = load_measured_friction(path)
    for kind in ("conservative", "paper", "efficiency"):
        model = fit_friction(catalogue, measured=measured, kind=kind)
        assert model.kind == "measured" and not model.has_gear_loss
        actuator = discrete_actuator(catalogue.motor("500267"), catalogue.gearhead("223084"), model)
        assert (actuator.viscous_friction, actuator.coulomb_friction) == (2.0e-4, 0.05)
        assert actuator.gear_efficiency == 1.0
