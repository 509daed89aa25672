"""Trajectory optimisation with the actuators fixed, as a fatrop stage chain.

The same NLP as `codesign.solvers.ipopt.builder.NlpBuilder` with `fixed_actuators=` (and
`ratings=`): semi-implicit Euler, the torques eliminated by inverse dynamics, the limit rows,
the node bounds, free final times and the terminal cost, on the co-design's stage chain
(`codesign.solvers.fatrop.chain.StageChain`) without the design in the state. The actuators
and the ratings are parameters (`codesign.solvers.fatrop.fixed_stages`), so a compiled solver
serves every design of its shape: component selection compiles one per process, not one per
catalogue design. A rated solve's RMS rows couple a task's intervals; they are running sums
carried in the state, 0 at the task's start and bounded by 1 at its last node.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from codesign.model.actuation import PEAK_TORQUE_FACTOR, ActuatorParameters, has_gear_loss
from codesign.model.ratings import DriveRatings
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.setup import ProblemSetup
from codesign.solvers.cache import SolverCache
from codesign.solvers.description import ProblemDescription
from codesign.solvers.fatrop.chain import ASSEMBLY_SOURCES, CACHE_SIZE, CompiledChain, StageChain
from codesign.solvers.fatrop.fixed_stages import fixed_stage_kinds
from codesign.solvers.fatrop.layout import StageLayout
from codesign.solvers.fatrop.parameters import stage_parameters
from codesign.solvers.fatrop.stage_nlp import StageKinds, StageNlp

Vector = npt.NDArray[np.float64]


class StageTrajectories(StageChain):
    """The trajectory optimisation of one set of tasks for fixed actuators, as a stage chain."""

    cache = SolverCache[CompiledChain](CACHE_SIZE)
    sources: ClassVar[tuple[Path, ...]] = (*ASSEMBLY_SOURCES, Path(__file__))

    def __init__(
        self,
        robot: RobotModel,
        tasks: tuple[TaskSpec, ...],
        setup: ProblemSetup,
        actuators: Sequence[ActuatorParameters],
        ratings: Sequence[DriveRatings] | None = None,
    ) -> None:
        self.ratings = None if ratings is None else tuple(ratings)
        layout = StageLayout(
            robot.nv,
            len(tasks),
            setup.transcription.points,
            setup.solver.stage_intervals,
            limited=int(robot.limited_joints.size),
            carried=robot.nv if self.ratings is not None else 0,
        )
        super().__init__(robot, tasks, setup, layout, fixed_actuators=actuators)

    @property
    def rated(self) -> bool:
        return self.ratings is not None

    @property
    def gear_loss(self) -> bool:
        """Whether the graph carries the load-dependent gear loss (an efficiency below 1)."""
        return has_gear_loss(self.fixed_actuators)

    def cache_key(self) -> tuple:
        """The shape's key (the layout says rated or not) and whether the graph has gear loss."""
        return (*super().cache_key(), self.gear_loss)

    def stage_kinds(self) -> StageKinds:
        return fixed_stage_kinds(
            self.robot,
            self.setup.transcription,
            sorted(set(self.layout.segments), reverse=True),
            rated=self.rated,
            gear_loss=self.gear_loss,
        )

    # -- the actuators and ratings as numbers ---------------------------------------------------

    def _ratios(self) -> Vector:
        return np.array([float(act.gear_ratio) for act in self.fixed_actuators])

    def _max_motor_speed(self) -> Vector:
        """Per joint, rad/s: the rated max motor speed, inf when unrated or unlimited."""
        if self.ratings is None:
            return np.full(self.robot.nv, np.inf)
        return np.array([r.max_motor_speed for r in self.ratings], dtype=float)

    def actuator_blocks(self, description: ProblemDescription) -> dict[str, Vector]:
        """The interval stages' extra blocks by name (`codesign.solvers.fatrop.fixed_stages`)."""
        ratios = self._ratios()
        nominal = np.array([float(act.nominal_torque) for act in self.fixed_actuators])
        torque = 1.0 / (PEAK_TORQUE_FACTOR * nominal)
        speed = 1.0 / np.asarray(self.robot.v_max, dtype=float)
        rms = np.zeros(self.robot.nv)
        if self.ratings is not None:
            peak = np.array([r.peak_output_torque for r in self.ratings], dtype=float)
            continuous = np.array([r.continuous_output_torque for r in self.ratings], dtype=float)
            torque = np.maximum(torque, ratios / peak)
            speed = np.maximum(speed, ratios / self._max_motor_speed())
            rms = (ratios / continuous) ** 2
        return {
            "actuators": description.fixed_actuators,
            "torque_factor": torque,
            "speed_factor": speed,
            "rms_weight": rms,
        }

    def parameters(
        self,
        nlp: StageNlp,
        description: ProblemDescription,
        scale: Vector,
        objective_scale: float = 1.0,
    ) -> Vector:
        blocks = self.actuator_blocks(description)
        return stage_parameters(nlp, description, scale, objective_scale, blocks)

    # -- the carried RMS sums -------------------------------------------------------------------

    def start_carried(
        self, x0: Vector, scale: Vector, description: ProblemDescription, task: int
    ) -> None:
        """The guess's running mean of tau_m^2 (n / tau_cont)^2 at each stage's node."""
        if not self.rated:
            return
        lay = self.layout
        tau = description.tasks[task].guess[3]
        rms = self.actuator_blocks(description)["rms_weight"]
        sums = np.cumsum(tau**2 * rms / (lay.points - 1), axis=0)
        running = np.vstack([np.zeros((1, self.robot.nv)), sums])
        x0[self.slots.tasks[task].carried] = running[self.slots.stage_nodes]

    def bound_carried(self, lower: Vector, upper: Vector, description: ProblemDescription) -> None:
        """Rated: the sums start at 0 and end at most 1 (the RMS rows); the moving stage
        nodes' speeds within the rated motor speed (the inner nodes' are rows)."""
        if not self.rated:
            return
        speed = self._max_motor_speed() / self._ratios()
        first = self.slots.tasks[0].carried[0]
        lower[first], upper[first] = 0.0, 0.0
        for at in self.slots.tasks:
            upper[at.carried[-1]] = 1.0
            moving = at.v[1:]
            lower[moving] = np.maximum(lower[moving], -speed)
            upper[moving] = np.minimum(upper[moving], speed)

    def design_vector(self, x: Vector) -> None:
        return None
