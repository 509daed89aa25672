"""The actuation model of one joint: motor, gearhead, friction, power and limits (paper Sec. III).

One interface serves both kinds of actuator. A *parametric* actuator has every parameter as an
expression of the design variables (motor mass m, gear ratio n) through the catalogue fits, so
its fields may be casadi symbols. A *discrete* actuator holds the floats of a real motor +
gearhead pair. The functions below are pure arithmetic with no branching on values, so they take
floats, numpy arrays and casadi SX/MX alike. Every quantity is in SI units. Motor-side values
carry ``motor_`` names or an ``_m`` suffix; joint-side values relate to them through ``w_m = n
qd`` and ``tau_joint = n tau_m``.

Constraint residuals are written ``g <= 0``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from types import ModuleType
from typing import Any, Protocol

import numpy as np

from catalogues.fits import MotorFits
from catalogues.friction import FrictionModel, pair_friction
from catalogues.records import GearheadRecord, MotorRecord
from codesign.errors import CatalogueError

Expression = Any
"""A float, a numpy array or a casadi SX/MX expression."""

PEAK_TORQUE_FACTOR = 3.0
"""Peak motor torque as a multiple of nominal torque (paper: a few seconds at 3 tau_nom)."""


def _math_module(*values: Expression) -> ModuleType:
    """casadi if any value is a casadi object, else numpy (for tanh and friends)."""
    if any(type(value).__module__.split(".")[0] == "casadi" for value in values):
        import casadi

        return casadi
    return np


@dataclass(frozen=True, slots=True)
class ActuatorParameters:
    """Drivetrain parameters of one joint (floats or casadi expressions, SI units)."""

    gear_ratio: Expression
    """Reduction n (motor speed / joint speed)."""
    rotor_inertia: Expression
    """Motor-side inertia I in kg m^2 (rotor, plus the gearhead's input inertia if discrete)."""
    motor_constant: Expression
    """K_m = K_t / sqrt(R) in N m/sqrt(W)."""
    nominal_power: Expression
    """Power limit P_nom in W."""
    nominal_torque: Expression
    """Max continuous motor torque tau_nom in N m."""
    stall_torque: Expression
    """Stall torque tau_stall in N m."""
    viscous_friction: Expression
    """Motor-side viscous coefficient d_v in N m s/rad."""
    coulomb_friction: Expression
    """Motor-side Coulomb torque d_c in N m."""
    motor_mass: Expression
    """kg."""
    gearhead_mass: Expression
    """kg."""
    gear_efficiency: Expression = 1.0
    """Gear efficiency eta of the load-dependent loss (`gear_output_drive`); 1.0: none."""
    gearhead_peak_torque: Expression = math.inf
    """Max |joint torque| n tau_m the gearhead takes, N m (`gearhead_torque_residuals`): the
    catalogue law T_int(m, n) of a parametric actuator (`catalogues.gearhead_torque`); inf: no
    limit. A discrete actuator keeps inf: a real gearhead's ratings enter fixed-design solves
    as `codesign.model.ratings.DriveRatings` (its intermittent torque at every node, with its
    continuous torque and input speed), so the NLP row stays inactive there."""

    @property
    def actuator_mass(self) -> Expression:
        """Motor plus gearhead mass in kg."""
        return self.motor_mass + self.gearhead_mass


def parametric_actuator(
    motor_mass: Expression,
    gear_ratio: Expression,
    fits: MotorFits,
    friction: FrictionModel,
    gearhead_mass: Expression,
    gearhead_peak_torque: Expression = math.inf,
) -> ActuatorParameters:
    """Actuator whose parameters are the catalogue fits evaluated at (motor mass, gear ratio).

    Args:
        motor_mass: Motor mass m in kg (float or casadi symbol).
        gear_ratio: Reduction n (float or casadi symbol).
        fits: Linear fits of the motor parameters on mass.
        friction: Friction model d_v(m, n), d_c(m, n).
        gearhead_mass: Gearhead mass in kg: the nominal one
            (`catalogues.fits.nominal_gearhead_mass`) or the fitted law at (m, n).
        gearhead_peak_torque: Max |n tau_m| in N m, the fitted law T_int(m, n)
            (`catalogues.gearhead_torque`); inf: no gearhead limit.
    """
    return ActuatorParameters(
        gear_ratio=gear_ratio,
        rotor_inertia=fits.rotor_inertia(motor_mass),
        motor_constant=fits.motor_constant(motor_mass),
        nominal_power=fits.nominal_power(motor_mass),
        nominal_torque=fits.nominal_torque(motor_mass),
        stall_torque=fits.stall_torque(motor_mass),
        viscous_friction=friction.viscous_friction(motor_mass, gear_ratio),
        coulomb_friction=friction.coulomb_friction(motor_mass, gear_ratio),
        motor_mass=motor_mass,
        gearhead_mass=gearhead_mass,
        gear_efficiency=friction.gear_efficiency(motor_mass, gear_ratio),
        gearhead_peak_torque=gearhead_peak_torque,
    )


def discrete_actuator(
    motor: MotorRecord,
    gearhead: GearheadRecord,
    friction: FrictionModel | None = None,
) -> ActuatorParameters:
    """Actuator built from a real catalogue motor and gearhead (floats).

    Args:
        motor: The motor; it must have full actuation data (`MotorRecord.selectable`).
        gearhead: The gearhead; its input-side inertia adds to the rotor inertia.
        friction: Supplies measured friction for the pair when it has one; ``None`` (or no
            measurement) uses the catalogue derivation `catalogues.friction.pair_friction`.

    Raises:
        CatalogueError: the motor lacks a value the model needs, or the gearhead lacks a mass or
            inertia.
    """
    missing = list(motor.missing_fields)
    missing += [
        f"gearhead {name}" for name in ("mass", "inertia") if math.isnan(getattr(gearhead, name))
    ]
    if missing:
        raise CatalogueError(
            f"cannot model {motor.label} with {gearhead.label}: missing {', '.join(missing)}",
            hint="choose another part, or complete its row in a user catalogue file",
        )
    values = (
        friction.for_pair(motor, gearhead)
        if friction is not None
        else pair_friction(motor, gearhead)
    )
    return ActuatorParameters(
        gear_ratio=gearhead.ratio,
        rotor_inertia=motor.rotor_inertia + gearhead.inertia,
        motor_constant=motor.motor_constant,
        nominal_power=motor.nominal_power,
        nominal_torque=motor.nominal_torque,
        stall_torque=motor.stall_torque,
        viscous_friction=values.viscous,
        coulomb_friction=values.coulomb,
        motor_mass=motor.mass,
        gearhead_mass=gearhead.mass,
        gear_efficiency=values.efficiency,
    )


def motor_speed(params: ActuatorParameters, joint_velocity: Expression) -> Expression:
    """Motor speed w_m = n qd in rad/s."""
    return params.gear_ratio * joint_velocity


def reflected_inertia(params: ActuatorParameters) -> Expression:
    """Motor-side inertia seen at the joint, n^2 I, in kg m^2 (the armature)."""
    return params.gear_ratio**2 * params.rotor_inertia


def friction_torque(
    params: ActuatorParameters, motor_speed: Expression, smoothing: Expression
) -> Expression:
    """Motor-side friction torque d_v w_m + d_c tanh(w_m / smoothing) in N m.

    The sign makes friction a load the motor overcomes: it enters the joint dynamics on the left,
    ``(D + N^2 I) qdd + ... + tau_f = N tau_m``, and always dissipates (``w_m tau_f >= 0``). The
    paper's (22) carries a minus sign, which in that equation would feed energy in.

    Args:
        params: The actuator.
        motor_speed: w_m in rad/s.
        smoothing: Speed in rad/s over which tanh replaces sign(w_m); > 0.
    """
    backend = _math_module(motor_speed, params.coulomb_friction, smoothing)
    return friction_torque_signed(params, motor_speed, backend.tanh(motor_speed / smoothing))


def friction_torque_signed(
    params: ActuatorParameters, motor_speed: Expression, speed_sign: Expression
) -> Expression:
    """`friction_torque` given its smoothed sign tanh(w_m / smoothing), N m (the simulation
    computes that once per step for the friction and the gear loss alike)."""
    return params.viscous_friction * motor_speed + params.coulomb_friction * speed_sign


def joint_friction_torque(
    params: ActuatorParameters, joint_velocity: Expression, smoothing: Expression
) -> Expression:
    """Friction torque at the joint, n tau_f(n qd), in N m (`smoothing` in motor rad/s)."""
    return params.gear_ratio * friction_torque(
        params, motor_speed(params, joint_velocity), smoothing
    )


GEAR_TORQUE_SMOOTHING = 0.1
"""Joint-side torque in N m over which |tau_out| is smoothed in the gear loss (sqrt(x^2 + e^2)).

The smoothing adds at most c2 e (about 20 mN m at the joint) where the torque crosses zero
(docs/decisions.md, "Gear-loss torque smoothing 0.1 N m")."""


def has_gear_loss(actuators: Sequence[ActuatorParameters]) -> bool:
    """Whether any actuator has a load-dependent gear loss (an efficiency that is not 1.0).

    A symbolic efficiency counts as a loss; the models without one hold the float 1.0.
    """
    return any(
        not (isinstance(act.gear_efficiency, int | float) and act.gear_efficiency == 1.0)
        for act in actuators
    )


def stacked_actuators(actuators: Sequence[ActuatorParameters]) -> ActuatorParameters:
    """Numeric actuators stacked into one, each field an array of shape (nv,): the functions
    here then compute every joint at once (numpy broadcasts over nodes and tasks)."""
    return ActuatorParameters(
        **{
            item.name: np.array([float(getattr(act, item.name)) for act in actuators])
            for item in fields(ActuatorParameters)
        }
    )


def gear_loss_factors(efficiency: Expression) -> tuple[Expression, Expression]:
    """(c1, c2) = ((1/eta + eta) / 2, (1/eta - eta) / 2): c1 + c2 = 1/eta, c1 - c2 = eta."""
    return 0.5 * (1.0 / efficiency + efficiency), 0.5 * (1.0 / efficiency - efficiency)


def gear_output_drive(
    params: ActuatorParameters,
    output_torque: Expression,
    motor_speed: Expression,
    smoothing: Expression,
) -> Expression:
    """Joint-side torque n tau_in the gear input needs to deliver `output_torque`, N m.

    Driving (power flowing to the load, ``tau_out qd > 0``) the motor side supplies
    ``tau_out / eta``; back-driven it receives ``tau_out eta``. Since sign(tau_out qd) =
    sign(tau_out) sign(qd), both cases are ``c1 tau_out + c2 |tau_out| sign(w_m)``
    (`gear_loss_factors`): a Coulomb friction whose size is proportional to the transmitted
    torque. Smooth: ``|tau_out|`` by sqrt(tau^2 + e^2) with e = `GEAR_TORQUE_SMOOTHING`, and
    sign(w_m) by tanh(w_m / smoothing), the same as the Coulomb term of `friction_torque`, so
    the two smoothings act on quantities of their own kind (docs/decisions.md, "Smoothing
    |tau_out| and sign(w_m) separately").

    Args:
        params: The actuator (its `gear_efficiency`).
        output_torque: Torque the gear delivers to the link, N m (the rigid-body torque).
        motor_speed: w_m in rad/s.
        smoothing: Motor speed over which tanh replaces sign(w_m), rad/s; > 0.
    """
    backend = _math_module(output_torque, motor_speed, params.gear_efficiency)
    c1, c2 = gear_loss_factors(params.gear_efficiency)
    sign = backend.tanh(motor_speed / smoothing)
    return gear_output_drive_signed(c1, c2, output_torque, sign, backend.sqrt)


def gear_output_drive_signed(
    c1: Expression,
    c2: Expression,
    output_torque: Expression,
    speed_sign: Expression,
    sqrt: Any = np.sqrt,
) -> Expression:
    """`gear_output_drive` from its factors (`gear_loss_factors`) and the smoothed sign
    tanh(w_m / smoothing) of the motor speed, N m."""
    size = sqrt(output_torque**2 + GEAR_TORQUE_SMOOTHING**2)
    return c1 * output_torque + c2 * size * speed_sign


def gear_output_drive_slope(
    params: ActuatorParameters,
    output_torque: Expression,
    motor_speed: Expression,
    smoothing: Expression,
) -> Expression:
    """d `gear_output_drive` / d output_torque (numpy), for the simulation's implicit step."""
    c1, c2 = gear_loss_factors(params.gear_efficiency)
    return gear_output_drive_slope_signed(c1, c2, output_torque, np.tanh(motor_speed / smoothing))


def gear_output_drive_slope_signed(
    c1: Expression, c2: Expression, output_torque: Expression, speed_sign: Expression
) -> Expression:
    """`gear_output_drive_slope` from its factors and the smoothed sign (numpy)."""
    size = np.sqrt(output_torque**2 + GEAR_TORQUE_SMOOTHING**2)
    return c1 + c2 * output_torque / size * speed_sign


class MotorRatings(Protocol):
    """What the power and limit formulas read: an `ActuatorParameters` or a catalogue
    `MotorRecord` (same names, so selection checks a part with the NLP's own formulas)."""

    @property
    def motor_constant(self) -> Expression: ...
    @property
    def nominal_torque(self) -> Expression: ...
    @property
    def stall_torque(self) -> Expression: ...


def electrical_power(
    params: MotorRatings, motor_speed: Expression, motor_torque: Expression
) -> Expression:
    """Electrical power P = w_m tau_m + tau_m^2 / K_m^2 in W (paper (19))."""
    return motor_speed * motor_torque + motor_torque**2 / params.motor_constant**2


def peak_motor_torque(params: MotorRatings) -> Expression:
    """The peak torque limit 3 tau_nom in N m (paper (14))."""
    return PEAK_TORQUE_FACTOR * params.nominal_torque


def back_emf_torque(
    params: MotorRatings, motor_speed: Expression, motor_torque: Expression
) -> Expression:
    """``tau_m + K_m^2 w_m`` in N m; the voltage limit keeps it within +-tau_stall (paper (21))."""
    return motor_torque + params.motor_constant**2 * motor_speed


def no_load_speed(params: MotorRatings) -> Expression:
    """``tau_stall / K_m^2`` in rad/s: where the voltage limit (21) meets zero torque, the top of
    the motor's torque-speed envelope (maxon's no-load speed, without friction)."""
    return params.stall_torque / params.motor_constant**2


def torque_limit_residuals(
    params: ActuatorParameters, motor_torque: Expression
) -> tuple[Expression, Expression]:
    """``|tau_m| <= 3 tau_nom`` as two residuals ``<= 0``: (upper, lower) (paper (14))."""
    peak = peak_motor_torque(params)
    return motor_torque - peak, -motor_torque - peak


def power_limit_residual(
    params: ActuatorParameters, motor_speed: Expression, motor_torque: Expression
) -> Expression:
    """``P <= P_nom`` as a residual ``<= 0`` (paper (15))."""
    return electrical_power(params, motor_speed, motor_torque) - params.nominal_power


def speed_limit_residuals(
    params: ActuatorParameters, motor_speed: Expression, motor_torque: Expression
) -> tuple[Expression, Expression]:
    """The voltage limit ``|tau_m + K_m^2 w_m| <= tau_stall`` as two residuals ``<= 0``.

    This is the linear envelope form of the torque-dependent speed limit (paper (21)): with
    ``V = R tau_m / K_t + K_t w_m`` and ``tau_stall = V_max K_t / R`` it reads ``|V| <= V_max``.
    Returns (upper, lower).
    """
    torque = back_emf_torque(params, motor_speed, motor_torque)
    return torque - params.stall_torque, -torque - params.stall_torque


def gearhead_torque_residuals(
    params: ActuatorParameters, motor_torque: Expression
) -> tuple[Expression, Expression]:
    """``|n tau_m| <= T_int`` as two residuals ``<= 0`` in N m: (upper, lower).

    The joint torque n tau_m is what component selection checks against a gearhead's max
    intermittent torque (`codesign.selection.loads.JointLoads.peak_torque`); -inf when the
    actuator has no gearhead limit.
    """
    joint_torque = params.gear_ratio * motor_torque
    return (
        joint_torque - params.gearhead_peak_torque,
        -joint_torque - params.gearhead_peak_torque,
    )
