"""Where a trajectory's energy goes: the exact split of the reported energy into its causes.

The reported energy is ``E = sum_k dt sum_j max(P_kj, 0)`` with ``P = w tau_m + tau_m^2 / K_m^2``
at the speed each interval moves at, ``w = n v_{k+1}`` (`codesign.ocp.evaluation`). Writing
``max(P, 0) = P + max(-P, 0)`` and the motor's mechanical power ``w tau_m`` by the drive
equation ``n tau_m = G(tau_rigid) + n^2 I a + n (d_v n v_k + d_c tanh(n v_k / s))`` splits E
exactly into

- copper: ``dt sum tau_m^2 / K_m^2``, the winding's resistive loss;
- gear and Coulomb: ``dt sum v_{k+1} (G(tau_rigid) - tau_rigid + n d_c tanh(.))``, the gear loss
  (load-dependent, `efficiency` model) plus the constant Coulomb friction (other models);
- viscous: ``dt sum v_{k+1} n d_v n v_k``;
- mechanical: the rest of ``dt sum w tau_m``, i.e. the net work into the links and the rotors
  ``dt sum v_{k+1} (tau_rigid + n^2 I a)`` (recomputed independently by `mechanical_check`);
- negative discarded: ``dt sum max(-P, 0)``, what a joint gives back while braking, which the
  cost does not credit (no regeneration).

The five sum to E to rounding (about 1e-15 J); taking mechanical as the remainder is what makes
that hold for a solution whose torque defects are not exactly zero (IPOPT's, ~1e-9 N m).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from codesign.model.actuation import (
    ActuatorParameters,
    electrical_power,
    gear_output_drive,
    has_gear_loss,
)
from codesign.model.robot import RobotModel
from codesign.ocp.results import TaskTrajectory


@dataclass(frozen=True, slots=True)
class EnergySplit:
    """One task's (or a mean's) energy by cause, J; the fields sum to the reported energy."""

    copper: float
    """Resistive loss in the windings, J."""
    gear_coulomb: float
    """Gear loss (load-dependent) plus constant Coulomb friction, J."""
    viscous: float
    """Viscous friction work, J."""
    mechanical: float
    """Net mechanical work into the links and rotors, J (negative when the task ends lower)."""
    negative_discarded: float
    """Braking power given back by the joints and not credited, J (>= 0)."""

    @property
    def total(self) -> float:
        """The sum: the reported energy, J."""
        return (
            self.copper
            + self.gear_coulomb
            + self.viscous
            + self.mechanical
            + self.negative_discarded
        )

    def as_dict(self) -> dict[str, float]:
        """Field name -> J, plus "total"."""
        values = {item.name: float(getattr(self, item.name)) for item in fields(self)}
        return {**values, "total": self.total}


SPLIT_FIELDS = tuple(item.name for item in fields(EnergySplit))
"""The cause names, in display order."""


def mean_split(splits: Sequence[EnergySplit]) -> EnergySplit:
    """The mean over tasks of each cause (so it sums to the mean energy)."""
    return EnergySplit(
        **{name: float(np.mean([getattr(s, name) for s in splits])) for name in SPLIT_FIELDS}
    )


def _rigid_torques(
    robot: RobotModel,
    actuators: Sequence[ActuatorParameters],
    payload_mass: float,
    trajectory: TaskTrajectory,
) -> npt.NDArray[np.float64]:
    """pin.rnea at every interval's (q_k, v_k, a_k), N m, shape (K, nv)."""
    masses = [float(act.motor_mass + act.gearhead_mass) for act in actuators]
    model = robot.model_with_masses(masses, payload_mass)
    data = model.createData()
    q, v, a = trajectory.q, trajectory.v, trajectory.a
    return np.array([pin.rnea(model, data, q[k], v[k], a[k]) for k in range(a.shape[0])])


def energy_split(
    robot: RobotModel,
    trajectory: TaskTrajectory,
    actuators: Sequence[ActuatorParameters],
    *,
    payload_mass: float,
    friction_smoothing: float,
) -> EnergySplit:
    """The exact split of `trajectory.energy` (module docstring), J."""
    dt = trajectory.duration / (trajectory.q.shape[0] - 1)
    ratio = np.array([float(act.gear_ratio) for act in actuators])
    viscous = np.array([float(act.viscous_friction) for act in actuators])
    coulomb = np.array([float(act.coulomb_friction) for act in actuators])
    v_now, v_next, tau = trajectory.v[:-1], trajectory.v[1:], trajectory.tau_m
    speed = ratio * v_next  # the motor speed power is priced at
    power = np.column_stack(
        [
            np.asarray(electrical_power(act, speed[:, j], tau[:, j]), dtype=float)
            for j, act in enumerate(actuators)
        ]
    )
    gear_loss = np.zeros_like(tau)
    constant = v_next * ratio * coulomb * np.tanh(ratio * v_now / friction_smoothing)
    if has_gear_loss(actuators):
        rigid = _rigid_torques(robot, actuators, payload_mass, trajectory)
        driven = np.column_stack(
            [
                gear_output_drive(act, rigid[:, j], ratio[j] * v_now[:, j], friction_smoothing)
                for j, act in enumerate(actuators)
            ]
        )
        gear_loss = v_next * (driven - rigid)
    motor_constant = np.array([float(act.motor_constant) for act in actuators])
    copper = dt * float(np.sum(tau**2 / motor_constant**2))
    gear_coulomb = dt * float(np.sum(constant + gear_loss))
    viscous_work = dt * float(np.sum(v_next * ratio * viscous * ratio * v_now))
    motor_work = dt * float(np.sum(speed * tau))
    return EnergySplit(
        copper=copper,
        gear_coulomb=gear_coulomb,
        viscous=viscous_work,
        mechanical=motor_work - gear_coulomb - viscous_work,
        negative_discarded=dt * float(np.sum(np.maximum(-power, 0.0))),
    )


def mechanical_check(
    robot: RobotModel,
    trajectory: TaskTrajectory,
    actuators: Sequence[ActuatorParameters],
    *,
    payload_mass: float,
) -> float:
    """``dt sum v_{k+1} (tau_rigid + n^2 I a)``, J: the mechanical part computed directly."""
    dt = trajectory.duration / (trajectory.q.shape[0] - 1)
    ratio = np.array([float(act.gear_ratio) for act in actuators])
    inertia = np.array([float(act.rotor_inertia) for act in actuators])
    rigid = _rigid_torques(robot, actuators, payload_mass, trajectory)
    return dt * float(np.sum(trajectory.v[1:] * (rigid + ratio**2 * inertia * trajectory.a)))
