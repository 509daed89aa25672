"""Winding temperature of a motor from maxon's two-node thermal network, over a duty cycle.

maxon gives two thermal resistances and two time constants per motor: R_th1 (winding to housing),
R_th2 (housing to ambient), tau_w (the winding's heat capacity times R_th1) and tau_s (the
housing's heat capacity times R_th2). With winding and housing temperatures T_w, T_h above the
ambient T_a written as rises th_w, th_h, the network is

    C_w dth_w/dt = P(t) - (th_w - th_h) / R_th1,       C_w = tau_w / R_th1,
    C_h dth_h/dt = (th_w - th_h) / R_th1 - th_h / R_th2,  C_h = tau_s / R_th2.

The heat source is the copper loss I^2 R = tau_m^2 / K_m^2, with K_m = K_t / sqrt(R) at maxon's
25 degC reference; the resistance rises with the winding temperature, R(T_w) = R_25 (1 +
alpha (T_w - 25 degC)), alpha = `COPPER_TEMPERATURE_COEFFICIENT`, so P = P_25 (1 + alpha (T_a +
th_w - 25)). That keeps the network linear in its state, with a loss that grows with it (a loss
so high that alpha P_25 (R_th1 + R_th2) >= 1 runs away: no steady state exists). Iron and
bearing losses, and the fall of K_t with magnet temperature, are not modelled; at maxon's
nominal torque the copper loss alone gives 80-110 degC steady state against the
125 degC the rating implies for the bundled bare EC flat motors, so the check is optimistic for
motors that run near their nominal speed for long.

A duty cycle is piecewise constant (one loss per collocation interval), so each interval is
propagated exactly by the matrix exponential of the affine system; the cycle repeated for ever
settles to the periodic state that `winding_temperature` solves for directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from catalogues.records import MotorRecord

COPPER_TEMPERATURE_COEFFICIENT = 0.0039
"""alpha of the winding resistance, 1/K (maxon's value for copper)."""
REFERENCE_TEMPERATURE = 25.0
"""degC at which maxon gives the terminal resistance."""

Vector = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class ThermalNetwork:
    """The two-node winding/housing network of one motor (K/W, s, degC)."""

    winding_housing: float
    """R_th1, K/W."""
    housing_ambient: float
    """R_th2, K/W."""
    winding_time_constant: float
    """tau_w, s."""
    motor_time_constant: float
    """tau_s, s."""
    max_winding_temperature: float
    """degC."""
    temperature_coefficient: float = COPPER_TEMPERATURE_COEFFICIENT
    """alpha, 1/K; 0 keeps the resistance at its 25 degC value."""

    @classmethod
    def from_motor(cls, motor: MotorRecord) -> ThermalNetwork | None:
        """The motor's network, or None when the catalogue lacks one of its five figures."""
        values = (
            motor.thermal_resistance_winding_housing,
            motor.thermal_resistance_housing_ambient,
            motor.thermal_time_constant_winding,
            motor.thermal_time_constant_motor,
            motor.max_winding_temperature,
        )
        if not all(math.isfinite(v) and v > 0.0 for v in values):
            return None
        return cls(*values)

    @property
    def total_resistance(self) -> float:
        """R_th1 + R_th2, K/W: the steady rise per watt."""
        return self.winding_housing + self.housing_ambient

    @property
    def winding_capacity(self) -> float:
        """C_w = tau_w / R_th1, J/K."""
        return self.winding_time_constant / self.winding_housing

    @property
    def housing_capacity(self) -> float:
        """C_h = tau_s / R_th2, J/K."""
        return self.motor_time_constant / self.housing_ambient

    def loss_factor(self, ambient: float) -> float:
        """R(T_a) / R_25: the copper loss at zero rise relative to the 25 degC loss."""
        return 1.0 + self.temperature_coefficient * (ambient - REFERENCE_TEMPERATURE)


@dataclass(frozen=True, slots=True, eq=False)
class DutyCycle:
    """A piecewise-constant copper loss, repeated for ever."""

    durations: Vector
    """Length of each piece, s, shape (K,)."""
    loss: Vector
    """Copper loss of each piece at the 25 degC resistance, W, shape (K,)."""

    @classmethod
    def from_torque(
        cls, motor_torque: npt.ArrayLike, durations: npt.ArrayLike, motor_constant: float
    ) -> DutyCycle:
        """The copper loss tau_m^2 / K_m^2 of motor torques held over the given durations.

        Args:
            motor_torque: Motor torque of each piece, N m, shape (K,).
            durations: s, shape (K,).
            motor_constant: K_m = K_t / sqrt(R_25), N m / sqrt(W).
        """
        torque = np.asarray(motor_torque, dtype=float).ravel()
        return cls(np.asarray(durations, dtype=float).ravel(), torque**2 / motor_constant**2)

    @property
    def period(self) -> float:
        """s."""
        return float(np.sum(self.durations))

    @property
    def mean_loss(self) -> float:
        """Time-averaged copper loss at 25 degC, W."""
        return float(np.sum(self.loss * self.durations) / self.period) if self.period else 0.0


@dataclass(frozen=True, slots=True)
class WindingTemperature:
    """Predicted winding temperature of one motor over its repeated duty cycle (degC)."""

    steady: float
    """The mean loss held for ever (inf: thermal runaway)."""
    peak: float
    """The highest winding temperature of the periodic cycle (inf: runaway)."""
    ambient: float
    limit: float
    """The motor's maximum winding temperature."""

    @property
    def margin(self) -> float:
        """Share of the allowed rise (limit - ambient) left at the peak; < 0: too hot."""
        allowed = self.limit - self.ambient
        if not math.isfinite(self.peak):
            return -math.inf
        return (self.limit - self.peak) / allowed if allowed > 0.0 else -math.inf

    @property
    def exceeded(self) -> bool:
        """Whether the peak is above the limit."""
        return not self.peak <= self.limit


def steady_rise(network: ThermalNetwork, mean_loss: float, ambient: float) -> float:
    """Steady winding rise over ambient, K, for a constant 25 degC loss (inf: runaway).

    th = P_25 (1 + alpha (T_a + th - 25)) (R_th1 + R_th2), solved for th.
    """
    gain = network.temperature_coefficient * mean_loss * network.total_resistance
    if gain >= 1.0:
        return math.inf
    return mean_loss * network.loss_factor(ambient) * network.total_resistance / (1.0 - gain)


def interval_maps(
    network: ThermalNetwork, cycle: DutyCycle, ambient: float
) -> tuple[Vector, Vector]:
    """Each piece's exact affine map th_end = Phi th_start + gamma on the rises (th_w, th_h).

    Returns:
        Phi, shape (K, 2, 2), and gamma, shape (K, 2).
    """
    c_w, c_h, r1, r2 = (
        network.winding_capacity,
        network.housing_capacity,
        network.winding_housing,
        network.housing_ambient,
    )
    alpha = network.temperature_coefficient
    count = cycle.loss.size
    system = np.zeros((count, 3, 3))
    system[:, 0, 0] = (alpha * cycle.loss - 1.0 / r1) / c_w
    system[:, 0, 1] = 1.0 / (r1 * c_w)
    system[:, 1, 0] = 1.0 / (r1 * c_h)
    system[:, 1, 1] = -(1.0 / r1 + 1.0 / r2) / c_h
    system[:, 0, 2] = cycle.loss * network.loss_factor(ambient) / c_w
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is a runaway, said below
        exponential = batched_expm(system * cycle.durations[:, None, None])
    return exponential[:, :2, :2], exponential[:, :2, 2]


def propagate(
    network: ThermalNetwork, cycle: DutyCycle, ambient: float, start: npt.ArrayLike
) -> Vector:
    """Rises (th_w, th_h) at the end of every piece from `start`, K, shape (K, 2)."""
    phi, gamma = interval_maps(network, cycle, ambient)
    state = np.asarray(start, dtype=float).copy()
    ends = np.empty((cycle.loss.size, 2))
    for k in range(cycle.loss.size):
        state = phi[k] @ state + gamma[k]
        ends[k] = state
    return ends


def periodic_start(network: ThermalNetwork, cycle: DutyCycle, ambient: float) -> Vector | None:
    """The rises at the start of the cycle once repeating it no longer changes them.

    None when the repeated cycle runs away (the cycle map's spectral radius is >= 1).
    """
    phi, gamma = interval_maps(network, cycle, ambient)
    whole, offset = np.eye(2), np.zeros(2)
    for k in range(cycle.loss.size):
        whole, offset = phi[k] @ whole, phi[k] @ offset + gamma[k]
    if not (np.all(np.isfinite(whole)) and np.all(np.isfinite(offset))):
        return None  # the exponential overflowed: a loss so large that the winding runs away
    if np.max(np.abs(np.linalg.eigvals(whole))) >= 1.0:
        return None
    return np.linalg.solve(np.eye(2) - whole, offset)


def winding_temperature(
    network: ThermalNetwork, cycle: DutyCycle, ambient: float
) -> WindingTemperature:
    """Steady and peak winding temperature of `cycle` repeated for ever at `ambient` degC."""
    steady = ambient + steady_rise(network, cycle.mean_loss, ambient)
    if cycle.period <= 0.0:  # no time passes: the winding stays at ambient
        return WindingTemperature(ambient, ambient, ambient, network.max_winding_temperature)
    start = periodic_start(network, cycle, ambient)
    if start is None or not math.isfinite(steady):
        return WindingTemperature(math.inf, math.inf, ambient, network.max_winding_temperature)
    ends = propagate(network, cycle, ambient, start)
    peak = ambient + float(max(start[0], np.max(ends[:, 0], initial=-math.inf)))
    return WindingTemperature(steady, peak, ambient, network.max_winding_temperature)


def batched_expm(matrices: Vector) -> Vector:
    """exp(M) of a stack of small square matrices (scaling and squaring, Taylor to order 16).

    numpy has no matrix exponential and the project does not depend on scipy; the matrices here
    are 3 x 3 with norms far below one after scaling, where 16 Taylor terms are exact to double
    precision.
    """
    norm = float(np.max(np.abs(matrices).sum(axis=-1), initial=0.0))
    squarings = max(0, math.ceil(math.log2(norm / 0.25))) if norm > 0.25 else 0
    scaled = matrices / 2.0**squarings
    identity = np.broadcast_to(np.eye(matrices.shape[-1]), matrices.shape)
    result, term = identity.copy(), identity.copy()
    for order in range(1, 17):
        term = term @ scaled / order
        result = result + term
    for _ in range(squarings):
        result = result @ result
    return result
