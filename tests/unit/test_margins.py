"""Margins of every check, the thermal check rejecting what every other check accepts, and what
to relax when a joint has no pair left."""

from __future__ import annotations

import math

import numpy as np
import pytest

from catalogues.friction import PAPER_PAIRINGS
from catalogues.records import Catalogue
from codesign.selection.feasibility import pair_rejections
from codesign.selection.loads import JointLoads
from codesign.selection.margins import Check, CheckMargin, pair_margins
from codesign.selection.relax import relaxation

MOTOR, GEARHEAD = "339287", "203119"  # EC 45 flat 50 W with GP 42 C 26:1
HOLD = 3.0
"""Joint torque, N m: 0.115 N m at the motor (3 x tau_nom = 0.27), 3 of the gearhead's 7.5
continuous and 11.3 intermittent; at rest the electrical power is the copper loss, 9.7 W of 50."""


def _hold(on: float, off: float) -> JointLoads:
    """The elbow holds HOLD N m for `on` s, then nothing for `off` s, motionless, repeatedly."""
    return JointLoads.from_arrays(
        2, "elbow_pitch", [[HOLD, 0.0]], [[0.0, 0.0]], ["hold"], [[on, off]]
    )


def test_margin_is_the_share_of_the_limit_left() -> None:
    assert CheckMargin(Check.MOTOR_SPEED, 300.0, 400.0).margin == pytest.approx(0.25)
    over = CheckMargin(Check.MOTOR_POWER, 55.0, 50.0)
    assert over.margin == pytest.approx(-0.1) and over.relaxation == pytest.approx(0.1)
    assert over.exceeded() and not over.exceeded(tolerance=0.2)
    hot = CheckMargin(Check.WINDING_TEMPERATURE, 100.0, 125.0, reference=25.0)
    assert hot.margin == pytest.approx(0.25)  # 25 K of the 100 K allowed rise left
    unknown = CheckMargin(Check.GEARHEAD_PEAK_TORQUE, 3.0, math.nan)
    assert not unknown.checked and math.isnan(unknown.margin) and not unknown.exceeded()


def test_thermal_check_rejects_a_hold_every_other_check_accepts(catalogue: Catalogue) -> None:
    motor, gearhead = catalogue.motor(MOTOR), catalogue.gearhead(GEARHEAD)
    margins = pair_margins(_hold(10.0, 0.0), motor, gearhead)
    failing = margins.failing()
    assert [m.check for m in failing] == [Check.WINDING_TEMPERATURE]
    assert all(m.margin > 0.0 for m in margins.margins if m.check is not Check.WINDING_TEMPERATURE)
    # 9.76 W for ever through R_th1 + R_th2 = 10.48 K/W, the resistance rising with the
    # winding: P R / (1 - alpha P R) = 170 K over the ambient.
    loss = (HOLD / gearhead.ratio / motor.motor_constant) ** 2
    rise = loss * 10.48 / (1.0 - 0.0039 * loss * 10.48)
    assert margins.temperature is not None
    assert margins.temperature.peak == pytest.approx(25.0 + rise, rel=1e-9)
    assert rise == pytest.approx(170.2, abs=0.1)
    (rejection,) = pair_rejections(_hold(10.0, 0.0), motor, gearhead)
    assert rejection.reason.startswith("elbow_pitch: ")
    assert "EC 45 flat 339287" in rejection.reason and "125 °C" in rejection.reason


def test_a_short_duty_cycle_of_the_same_hold_passes(catalogue: Catalogue) -> None:
    motor, gearhead = catalogue.motor(MOTOR), catalogue.gearhead(GEARHEAD)
    margins = pair_margins(_hold(1.0, 9.0), motor, gearhead)
    assert margins.failing() == ()
    temperature = margins.temperature
    assert temperature is not None and 25.0 < temperature.steady < temperature.peak < 125.0
    # The mean loss is a tenth of the hold's: the steady rise is about P/10 (R_th1 + R_th2).
    loss = (HOLD / gearhead.ratio / motor.motor_constant) ** 2
    assert temperature.steady - 25.0 > 0.1 * loss * 10.48
    hotter = pair_margins(_hold(1.0, 9.0), motor, gearhead, ambient=40.0)
    assert hotter.temperature is not None and hotter.temperature.peak > temperature.peak + 15.0


def test_what_to_relax_names_the_commonest_check_and_a_heavier_motor(
    catalogue: Catalogue,
) -> None:
    loads = _hold(10.0, 0.0)
    motors = catalogue.filter_motors(bare_only=True, selectable_only=True)
    light = [m for m in motors if m.mass <= 0.11]
    rejections = [
        r
        for m in light
        for g in catalogue.gearheads_for(m.part_number)
        if abs(g.ratio - 26.0) < 6.0
        for r in pair_rejections(loads, m, g)
    ]
    assert rejections
    found = relaxation(
        loads, rejections, (0.11, 26.0), motors, catalogue,
        count=1, pairings=PAPER_PAIRINGS, tolerance=0.0, ambient=25.0,
    )  # fmt: skip
    assert found.commonest is Check.WINDING_TEMPERATURE
    assert found.pairs_tried == len({(r.motor_part, r.gearhead_part) for r in rejections})
    assert found.heavier is not None and found.heavier.extra_mass > 0.0
    assert not pair_rejections(loads, found.heavier.motor, found.heavier.gearhead)
    line = found.describe()
    assert line.startswith("elbow_pitch: all ") and "more winding temperature" in line
    assert f"{found.heavier.extra_mass:.2g} kg heavier motor" in line
    admitting = math.ceil(100.0 * max(dict(found.needed).values()) + 1e-9) / 100.0
    assert f"SelectionSettings.limit_tolerance = {admitting:g}, now 0)" in line, line
    needed = dict(found.needed)
    assert needed[Check.WINDING_TEMPERATURE] > 0.0
    # The closest pair is the one needing the least: no rejected pair needs less.
    for rejection in rejections:
        assert rejection.margins is not None
        worst = max(m.relaxation for m in rejection.margins.failing())
        assert worst >= max(needed.values()) - 1e-12


def test_loads_without_durations_skip_the_thermal_check(catalogue: Catalogue) -> None:
    loads = JointLoads.from_arrays(2, "elbow_pitch", [[HOLD]], [[0.0]], ["t"])
    margins = pair_margins(loads, catalogue.motor(MOTOR), catalogue.gearhead(GEARHEAD))
    assert margins.temperature is None
    thermal = margins.margin(Check.WINDING_TEMPERATURE)
    assert thermal is not None and not thermal.checked
    assert np.isfinite([m.margin for m in margins.margins if m.checked]).all()


def test_fitted_motors_borrow_the_nearest_catalogue_network(catalogue: Catalogue) -> None:
    import dataclasses

    from codesign.model.actuation import discrete_actuator
    from codesign.model.design import Design
    from codesign.model.thermal import DutyCycle, ThermalNetwork, winding_temperature
    from codesign.ocp.results import SolveResult, SolveStatus, TaskTrajectory
    from codesign.selection.fitted_thermal import codesign_temperatures, nearest_thermal_motor

    motors = catalogue.filter_motors(selectable_only=True)
    reference = nearest_thermal_motor(motors, 0.36)
    assert reference is not None and reference.family == "EC 60 flat"
    assert abs(reference.mass - 0.36) == min(
        abs(m.mass - 0.36) for m in motors if ThermalNetwork.from_motor(m) is not None
    )
    actuator = dataclasses.replace(
        discrete_actuator(reference, catalogue.gearhead("223084")), motor_constant=0.2
    )
    torque = np.full((4, 1), 0.5)
    task = TaskTrajectory(
        name="t", timepts=np.linspace(0.0, 2.0, 5), q=np.zeros((5, 1)), v=np.zeros((5, 1)),
        a=np.zeros((4, 1)), tau_m=torque, motor_speed=np.zeros((4, 1)), power=np.zeros((4, 1)),
        duration=2.0, energy=0.0, position_error=0.0, cost=0.0,
    )  # fmt: skip
    result = SolveResult(
        status=SolveStatus.CONVERGED, return_code="", iterations=1, wall_time=0.0,
        solver_time=0.0, evaluation_time=0.0, design=Design.uniform(1, 0.36, 15.0),
        actuators=(actuator,), tasks=(task,), objective=0.0, max_dynamics_residual=0.0,
        max_constraint_violation=0.0, power_smoothing=1.0,
    )  # fmt: skip
    (fitted,) = codesign_temperatures(result, motors, 30.0)
    assert fitted.reference == reference
    network = ThermalNetwork.from_motor(reference)
    assert network is not None
    expected = winding_temperature(network, DutyCycle(np.full(4, 0.5), np.full(4, 6.25)), 30.0)
    assert fitted.temperature == expected  # loss (0.5 / 0.2)^2 = 6.25 W with the fitted K_m
