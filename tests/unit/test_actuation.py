"""Actuation model and friction: hand-computed values for the paper's EC 90 flat + GP 52 C pair."""

from __future__ import annotations

import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from catalogues.fits import MotorFits, fit_motors, fittable_motors
from catalogues.friction import (
    PAPER_PAIRINGS,
    FrictionModel,
    fit_friction,
    load_measured_friction,
    pair_friction,
)
from catalogues.loading import load_catalogue
from catalogues.records import Catalogue
from codesign.errors import CatalogueError
from codesign.model.actuation import (
    ActuatorParameters,
    discrete_actuator,
    electrical_power,
    friction_torque,
    joint_friction_torque,
    motor_speed,
    parametric_actuator,
    power_limit_residual,
    reflected_inertia,
    speed_limit_residuals,
    torque_limit_residuals,
)

DATA = Path(__file__).resolve().parents[1] / "data" / "catalogues"

# EC 90 flat 500267 (48 V) and GP 52 C 223084 (91/6 = 15.17:1), copied from the bundled CSVs.
KT, R, I0, W0_RPM, TAU_NOM, TAU_STALL = 0.231, 0.844, 0.278, 1960.0, 0.964, 13.1
ROTOR, GEAR_INERTIA, N, ETA, TAU_C = 5060e-7, 16.8e-7, 91 / 6, 0.83, 15.0


@pytest.fixture(scope="module")
def fits(catalogue: Catalogue) -> MotorFits:
    return fit_motors(catalogue)


@pytest.fixture(scope="module")
def friction(catalogue: Catalogue) -> FrictionModel:
    return fit_friction(catalogue, extra_pairings=PAPER_PAIRINGS, kind="conservative")


@pytest.fixture(scope="module")
def paper_pair(catalogue: Catalogue) -> ActuatorParameters:
    return discrete_actuator(catalogue.motor("500267"), catalogue.gearhead("223084"))


def test_discrete_parameters_by_hand(paper_pair: ActuatorParameters) -> None:
    km = KT / math.sqrt(R)  # 0.25144 N m/sqrt(W)
    assert paper_pair.motor_constant == pytest.approx(0.25144, rel=1e-4)
    assert paper_pair.motor_constant == pytest.approx(km, rel=1e-12)
    assert paper_pair.gear_ratio == N
    assert paper_pair.rotor_inertia == pytest.approx(5076.8e-7, rel=1e-12)
    # n^2 I = (91/6)^2 * 5.0768e-4 = 230.028 * 5.0768e-4 = 0.11678 kg m^2
    assert reflected_inertia(paper_pair) == pytest.approx(0.116780, rel=1e-5)
    assert paper_pair.actuator_mass == pytest.approx(0.98 + 0.62, rel=1e-12)
    assert motor_speed(paper_pair, 2.0) == pytest.approx(2.0 * N, rel=1e-15)


def test_power_and_limits_by_hand(paper_pair: ActuatorParameters) -> None:
    w_m, tau_m = 100.0, 0.5
    # P = 100 * 0.5 + 0.5^2 * R / Kt^2 = 50 + 0.25 * 0.844 / 0.053361 = 53.954 W
    assert electrical_power(paper_pair, w_m, tau_m) == pytest.approx(53.9542, rel=1e-5)
    assert power_limit_residual(paper_pair, w_m, tau_m) == pytest.approx(53.9542 - 260.0, rel=1e-6)
    upper, lower = torque_limit_residuals(paper_pair, 2.0)  # peak torque 3 * 0.964 = 2.892 N m
    assert (upper, lower) == (pytest.approx(2.0 - 2.892), pytest.approx(-2.0 - 2.892))
    assert torque_limit_residuals(paper_pair, 3.0)[0] > 0.0
    assert torque_limit_residuals(paper_pair, -3.0)[1] > 0.0
    # Voltage envelope: tau + Km^2 w = 0.5 + 0.0632239 * 100 = 6.8224 N m, stall torque 13.1
    upper, lower = speed_limit_residuals(paper_pair, w_m, tau_m)
    assert upper == pytest.approx(6.82239 - 13.1, rel=1e-5)
    assert lower == pytest.approx(-6.82239 - 13.1, rel=1e-5)


def test_speed_envelope_reaches_no_load_speed(paper_pair: ActuatorParameters) -> None:
    """At zero torque the envelope allows tau_stall / K_m^2 = 207.2 rad/s; maxon: 1960 rpm."""
    top_speed = paper_pair.stall_torque / paper_pair.motor_constant**2
    assert top_speed == pytest.approx(W0_RPM * 2 * math.pi / 60, rel=0.02)
    assert speed_limit_residuals(paper_pair, 0.99 * top_speed, 0.0)[0] < 0.0
    assert speed_limit_residuals(paper_pair, -1.01 * top_speed, 0.0)[1] > 0.0


def test_pair_friction_by_hand(catalogue: Catalogue) -> None:
    values = pair_friction(catalogue.motor("500267"), catalogue.gearhead("223084"))
    w0 = W0_RPM * 2 * math.pi / 60  # 205.25 rad/s
    # d_v = Kt I0 / w0 = 0.231 * 0.278 / 205.25 = 3.1288e-4 N m s/rad
    assert values.viscous == pytest.approx(KT * I0 / w0, rel=1e-12)
    assert values.viscous == pytest.approx(3.1288e-4, rel=1e-4)
    # motor drives less than the gearhead's 15 N m: eta tau_nom = 0.800 < tau_c / n = 0.989 N m,
    # so d_c = 0.800 * (1 / 0.83 - 1) = (1 - eta) tau_nom = 0.1639 N m
    assert ETA * TAU_NOM < TAU_C / N
    assert values.coulomb == pytest.approx((1 - ETA) * TAU_NOM, rel=1e-12)
    assert values.coulomb == pytest.approx(0.16388, rel=1e-4)
    # sanity: 17 % of nominal torque as Coulomb; viscous loss at no-load speed 6.7 %
    assert values.coulomb / TAU_NOM == pytest.approx(0.17, rel=1e-9)
    assert values.viscous * w0 / TAU_NOM == pytest.approx(0.0666, rel=1e-3)


def test_gearhead_limited_pair(catalogue: Catalogue) -> None:
    """GP 52 C 223081 (4.33:1, 4 N m, 91 %) on 500267: tau_c / n = 0.923 > eta tau_nom = 0.877."""
    values = pair_friction(catalogue.motor("500267"), catalogue.gearhead("223081"))
    assert values.coulomb == pytest.approx(0.964 * 0.91 * (1 / 0.91 - 1), rel=1e-12)  # 0.0868
    strong = pair_friction(catalogue.motor("267121"), catalogue.gearhead("166937"))
    # EC 32 flat 15 W (25.5 mN m) on GP 32 C 27.6:1 (3.75 N m, 75 %): motor-limited, 25 %
    assert strong.coulomb == pytest.approx(0.25 * 0.0255, rel=1e-9)


def test_friction_is_sane_over_every_listed_pair(catalogue: Catalogue) -> None:
    """Positive, and d_c <= (1 - eta) tau_nom, which is <= 51 % for the 49 %-efficient GP 22."""
    ratios = []
    for motor in fittable_motors(catalogue):
        for gearhead in catalogue.gearheads_for(motor.part_number):
            values = pair_friction(motor, gearhead)
            assert values.viscous > 0.0 and values.coulomb > 0.0
            bound = (1 - gearhead.max_efficiency) * motor.nominal_torque
            assert values.coulomb <= bound * (1 + 1e-12)
            ratios.append(values.coulomb / motor.nominal_torque)
            # viscous loss at no-load speed: 4 % (EC 60) to 23 % (EC 14, 1.5 W) of tau_nom
            assert values.viscous * motor.no_load_speed <= 0.23 * motor.nominal_torque
    assert len(ratios) == 544
    assert 0.028 < min(ratios) and max(ratios) <= 0.51


def test_parametric_friction_fit(catalogue: Catalogue, friction: FrictionModel) -> None:
    assert friction.viscous.r_squared > 0.99 and friction.coulomb.r_squared > 0.8
    # at the paper's design point the fit is within 10 % of the real pair
    assert friction.coulomb_friction(0.98, N) == pytest.approx(0.16388, rel=0.10)
    assert friction.viscous_friction(0.98, N) == pytest.approx(3.1288e-4, rel=0.10)
    grid_m, grid_n = np.meshgrid(np.linspace(0.003, 2.0, 30), np.linspace(1.0, 500.0, 30))
    assert np.all(friction.viscous_friction(grid_m, grid_n) > 0.0)
    assert np.all(friction.coulomb_friction(grid_m, grid_n) > 0.0)
    assert friction.warnings_for(0.5, 15.0) == ()
    assert friction.warnings_for(1.5, 15.0)
    listed_only = fit_friction(
        catalogue, kind="conservative"
    )  # maxon's lists reach only 0.37 kg (EC 60 flat)
    assert listed_only.mass_range == (0.003, 0.37)
    assert listed_only.warnings_for(0.98, N)


def test_friction_dissipates_for_every_speed(paper_pair: ActuatorParameters) -> None:
    """Coasting must lose energy: w tau_f = d_v w^2 + d_c w tanh(w / s) >= 0 for all w."""
    speeds = np.linspace(-600.0, 600.0, 2401)
    for smoothing in (0.01, 1.0, 50.0):
        dissipated = speeds * friction_torque(paper_pair, speeds, smoothing)
        assert np.all(dissipated >= 0.0)
    joint_speeds = speeds / paper_pair.gear_ratio
    assert np.all(joint_speeds * joint_friction_torque(paper_pair, joint_speeds, 1.0) >= 0.0)


def test_coasting_joint_loses_energy(paper_pair: ActuatorParameters) -> None:
    """(n^2 I) qdd + n tau_f(n qd) = 0 (no motor torque): kinetic energy falls to zero."""
    inertia, velocity, step = reflected_inertia(paper_pair), 5.0, 1e-4
    energies = [0.5 * inertia * velocity**2]
    for _ in range(20000):
        velocity -= step * joint_friction_torque(paper_pair, velocity, 0.1) / inertia
        energies.append(0.5 * inertia * velocity**2)
    assert np.all(np.diff(energies) <= 1e-15)
    assert energies[-1] < 1e-3 * energies[0]


def test_parametric_symbolic_matches_float(fits: MotorFits, friction: FrictionModel) -> None:
    m, n, w, tau = (ca.SX.sym(name) for name in ("m", "n", "w", "tau"))

    def outputs(params: ActuatorParameters, w_m: object, tau_m: object) -> list[object]:
        return [
            params.rotor_inertia,
            params.motor_constant,
            params.nominal_power,
            params.nominal_torque,
            params.stall_torque,
            params.viscous_friction,
            params.coulomb_friction,
            params.actuator_mass,
            reflected_inertia(params),
            friction_torque(params, w_m, 0.5),
            electrical_power(params, w_m, tau_m),
            power_limit_residual(params, w_m, tau_m),
            *torque_limit_residuals(params, tau_m),
            *speed_limit_residuals(params, w_m, tau_m),
        ]

    symbolic = parametric_actuator(m, n, fits, friction, 0.62)
    function = ca.Function("actuator", [m, n, w, tau], outputs(symbolic, w, tau))
    for mass, ratio, w_m, tau_m in [
        (0.98, N, 100.0, 0.5),
        (0.36, 4.33, -50.0, 1.2),
        (0.15, 27.6, 3.0, -0.1),
    ]:
        numeric = outputs(parametric_actuator(mass, ratio, fits, friction, 0.62), w_m, tau_m)
        evaluated = [float(value) for value in function(mass, ratio, w_m, tau_m)]
        np.testing.assert_allclose(evaluated, [float(v) for v in numeric], rtol=1e-12)


def test_measured_friction_overrides(catalogue: Catalogue) -> None:
    measured = load_measured_friction(DATA / "measured_friction.csv")
    motor, gearhead = catalogue.motor("500267"), catalogue.gearhead("223084")
    model = fit_friction(catalogue, measured=measured)
    params = discrete_actuator(motor, gearhead, model)
    assert (params.viscous_friction, params.coulomb_friction) == (2.0e-4, 0.05)
    by_ratio = model.for_pair(motor, catalogue.gearhead("223081"))  # 4.333 within 0.5 % of 4.33
    assert (by_ratio.viscous, by_ratio.coulomb) == (1.5e-4, 0.03)
    assert "measured_friction.csv row 3" in by_ratio.source
    other = model.for_pair(motor, catalogue.gearhead("166937"))  # no measurement: derived
    assert other == pair_friction(motor, catalogue.gearhead("166937"))
    # parametric: power law through the two measured points, in ratio only
    assert model.coulomb_friction(0.3, N) == pytest.approx(0.05, rel=1e-9)
    assert model.coulomb_friction(0.9, 4.33) == pytest.approx(0.03, rel=1e-9)


@pytest.mark.parametrize(
    ("filename", "expected"),
    [
        ("measured_friction_negative.csv", "row 2, column 'coulomb_Nm': negative value -0.05"),
        ("measured_friction_no_key.csv", "needs a 'gearhead_part_number' or a 'ratio' column"),
        ("missing.csv", "not found"),
    ],
)
def test_measured_friction_errors(filename: str, expected: str) -> None:
    with pytest.raises(CatalogueError, match=expected):
        load_measured_friction(DATA / filename)


def test_measured_friction_must_be_positive(tmp_path: Path) -> None:
    path = tmp_path / "friction.csv"
    path.write_text("ratio,viscous_Nms_per_rad,coulomb_Nm\n15,0,0.05\n", encoding="utf-8")
    with pytest.raises(CatalogueError, match="row 2, column 'viscous_Nms_per_rad': friction must"):
        load_measured_friction(path)


def test_measured_row_with_unknown_gearhead(catalogue: Catalogue) -> None:
    path = DATA / "measured_friction.csv"
    small = load_catalogue(
        motor_files=[DATA / "user_motors.csv"],
        gearhead_files=[DATA / "user_gearheads.csv"],
        include_bundled=False,
    )
    with pytest.raises(CatalogueError, match="row 2, column 'gearhead_part_number': no gearhead"):
        fit_friction(small, measured=load_measured_friction(path))


def test_discrete_actuator_rejects_incomplete_parts(catalogue: Catalogue) -> None:
    with pytest.raises(CatalogueError, match="missing mass"):
        discrete_actuator(catalogue.motor("323772"), catalogue.gearhead("223084"))
