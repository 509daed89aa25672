"""The two-node thermal network against independent answers: the analytic step response, the
steady state P (R_th1 + R_th2), brute-force repetition of a cycle, and a fine RK4 integration of
the network with a temperature-dependent resistance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from catalogues.loading import load_catalogue
from codesign.model.thermal import (
    DutyCycle,
    ThermalNetwork,
    batched_expm,
    periodic_start,
    propagate,
    steady_rise,
    winding_temperature,
)

# EC 90 flat 500267: R_th1 1.82 K/W, R_th2 1.78 K/W, tau_w 54.3 s, tau_s 265 s, 125 degC.
NETWORK = ThermalNetwork(1.82, 1.78, 54.3, 265.0, 125.0, temperature_coefficient=0.0)


def analytic_step(network: ThermalNetwork, power: float, t: np.ndarray) -> np.ndarray:
    """Winding rise for a power step from ambient: th_ss + sum c_i v_i exp(lambda_i t), with the
    eigenvalues from the characteristic polynomial and the constants from th(0) = 0."""
    c_w, c_h = network.winding_capacity, network.housing_capacity
    r1, r2 = network.winding_housing, network.housing_ambient
    a11, a12 = -1.0 / (r1 * c_w), 1.0 / (r1 * c_w)
    a21, a22 = 1.0 / (r1 * c_h), -(1.0 / r1 + 1.0 / r2) / c_h
    trace, det = a11 + a22, a11 * a22 - a12 * a21
    root = math.sqrt(trace**2 / 4.0 - det)
    lam1, lam2 = trace / 2.0 + root, trace / 2.0 - root
    steady_w, steady_h = power * (r1 + r2), power * r2
    # Eigenvectors (a12, lam - a11); th(0) = 0 fixes the two constants.
    v1, v2 = np.array([a12, lam1 - a11]), np.array([a12, lam2 - a11])
    c1, c2 = np.linalg.solve(np.column_stack([v1, v2]), -np.array([steady_w, steady_h]))
    return steady_w + c1 * v1[0] * np.exp(lam1 * t) + c2 * v2[0] * np.exp(lam2 * t)


def test_step_response_matches_the_analytic_solution() -> None:
    power = 20.0
    rng = np.random.default_rng(3)
    durations = rng.uniform(0.5, 5.0, 600)  # uneven pieces: the propagation must not care
    cycle = DutyCycle(durations, np.full(durations.size, power))
    ends = propagate(NETWORK, cycle, 25.0, [0.0, 0.0])
    expected = analytic_step(NETWORK, power, np.cumsum(durations))
    assert np.max(np.abs(ends[:, 0] - expected)) < 1e-9 * power * NETWORK.total_resistance


def test_steady_state_is_power_times_total_resistance() -> None:
    cycle = DutyCycle(np.array([1.0]), np.array([12.5]))
    result = winding_temperature(NETWORK, cycle, 40.0)
    assert result.steady == pytest.approx(40.0 + 12.5 * (1.82 + 1.78), rel=1e-12)
    assert result.peak == pytest.approx(result.steady, rel=1e-9)  # constant loss: no ripple
    assert periodic_start(NETWORK, cycle, 40.0)[1] == pytest.approx(12.5 * 1.78, rel=1e-9)


def test_periodic_state_equals_repeating_the_cycle() -> None:
    """The cycle repeated 4000 times (40 000 s >> tau_s) lands on the solved periodic state."""
    cycle = DutyCycle(np.array([2.0, 3.0, 5.0]), np.array([60.0, 0.0, 5.0]))
    state = np.zeros(2)
    for _ in range(4000):
        state = propagate(NETWORK, cycle, 25.0, state)[-1]
    assert periodic_start(NETWORK, cycle, 25.0) == pytest.approx(state, abs=1e-9)
    result = winding_temperature(NETWORK, cycle, 25.0)
    # Mean loss 14.5 W: the steady value; the peak rides above it, after the 60 W piece.
    assert result.steady == pytest.approx(25.0 + 14.5 * 3.6, rel=1e-12)
    assert result.peak > result.steady
    ends = propagate(NETWORK, cycle, 25.0, state)
    assert result.peak == pytest.approx(25.0 + ends[0, 0], abs=1e-9)


def _rk4_winding(network: ThermalNetwork, cycle: DutyCycle, ambient: float, steps: int) -> float:
    """The network integrated directly, with R(T_w) = R_25 (1 + alpha (T_w - 25)), by RK4."""
    c_w, c_h = network.winding_capacity, network.housing_capacity
    r1, r2, alpha = (
        network.winding_housing,
        network.housing_ambient,
        network.temperature_coefficient,
    )

    def rate(x: np.ndarray, loss: float) -> np.ndarray:
        t_w, t_h = x
        heat = loss * (1.0 + alpha * (t_w - 25.0))
        return np.array(
            [(heat - (t_w - t_h) / r1) / c_w, ((t_w - t_h) / r1 - (t_h - ambient) / r2) / c_h]
        )

    x = np.array([ambient, ambient])
    for duration, loss in zip(cycle.durations, cycle.loss, strict=True):
        h = duration / steps
        for _ in range(steps):
            k1 = rate(x, loss)
            k2 = rate(x + h / 2 * k1, loss)
            k3 = rate(x + h / 2 * k2, loss)
            k4 = rate(x + h * k3, loss)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return float(x[0])


def test_hot_resistance_matches_a_direct_integration() -> None:
    network = ThermalNetwork(1.82, 1.78, 54.3, 265.0, 125.0)  # alpha = 0.0039
    cycle = DutyCycle(np.array([30.0, 20.0, 50.0]), np.array([40.0, 0.0, 10.0]))
    ends = propagate(network, cycle, 30.0, [0.0, 0.0])
    assert 30.0 + ends[-1, 0] == pytest.approx(_rk4_winding(network, cycle, 30.0, 400), abs=1e-7)


def test_hot_resistance_raises_the_steady_state_and_can_run_away() -> None:
    hot = ThermalNetwork(1.82, 1.78, 54.3, 265.0, 125.0)
    rise = steady_rise(hot, 10.0, 25.0)
    # th = P (1 + alpha th) R  ->  th = P R / (1 - alpha P R)
    assert rise == pytest.approx(10.0 * 3.6 / (1.0 - 0.0039 * 10.0 * 3.6), rel=1e-12)
    runaway = DutyCycle(np.array([1.0]), np.array([1.0 / (0.0039 * 3.6) * 1.01]))
    result = winding_temperature(hot, runaway, 25.0)
    assert math.isinf(result.peak) and result.exceeded and result.margin == -math.inf


def test_a_loss_so_large_the_exponential_overflows_runs_away_without_an_error() -> None:
    """A pair far from the co-design's ratio can ask a loss whose interval map overflows to inf;
    that is a runaway (it raised numpy's LinAlgError in eigvals, a traceback in the xArm7 run)."""
    hot = ThermalNetwork(1.82, 1.78, 54.3, 265.0, 125.0)
    huge = DutyCycle(np.array([0.5, 0.5]), np.array([1e9, 1e3]))
    result = winding_temperature(hot, huge, 25.0)
    assert math.isinf(result.peak) and result.exceeded


def test_margin_is_the_share_of_the_allowed_rise_left() -> None:
    cycle = DutyCycle(np.array([1.0]), np.array([25.0]))  # 25 W x 3.6 K/W = 90 K rise
    result = winding_temperature(NETWORK, cycle, 25.0)
    assert result.peak == pytest.approx(115.0)
    assert result.margin == pytest.approx(10.0 / 100.0)
    assert not result.exceeded


def test_batched_expm_agrees_with_eigendecomposition() -> None:
    rng = np.random.default_rng(0)
    matrices = rng.normal(scale=3.0, size=(20, 3, 3))
    values, vectors = np.linalg.eig(matrices)
    expected = (vectors * np.exp(values)[:, None, :]) @ np.linalg.inv(vectors)
    assert np.allclose(batched_expm(matrices), expected.real, rtol=1e-10, atol=1e-10)


def test_catalogue_motors_at_nominal_torque_stay_below_their_limit() -> None:
    """maxon's nominal torque is a continuous rating: the copper loss alone at it must stay below
    the maximum winding temperature, at the 25 degC ambient maxon rates at (80-110 degC here;
    the missing iron and bearing losses make up the rest of the rating)."""
    checked = 0
    for motor in load_catalogue().filter_motors(selectable_only=True):
        network = ThermalNetwork.from_motor(motor)
        if network is None:
            continue
        cycle = DutyCycle.from_torque([motor.nominal_torque], [1.0], motor.motor_constant)
        result = winding_temperature(network, cycle, 25.0)
        assert 75.0 < result.steady < motor.max_winding_temperature, motor.label
        checked += 1
    assert checked >= 20


def test_motor_without_thermal_figures_has_no_network() -> None:
    catalogue = load_catalogue()
    assert ThermalNetwork.from_motor(catalogue.motor("411812")) is None
    network = ThermalNetwork.from_motor(catalogue.motor("500267"))
    assert network is not None and network.total_resistance == pytest.approx(3.6)
