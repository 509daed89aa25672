"""The co-design as one stage chain solved by fatrop (`StageCodesign`): the state carries the
design gamma, so every stage sees it and the tasks share it through the chained copies.

The solve itself is the shared `codesign.solvers.fatrop.chain.StageChain`; the fixed-design
chain is `codesign.solvers.fatrop.fixed`.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from codesign.model.design import DesignBounds, ParametricActuation
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.setup import ProblemSetup
from codesign.solvers.cache import SolverCache
from codesign.solvers.description import ProblemDescription
from codesign.solvers.fatrop.chain import CACHE_SIZE, CompiledChain, StageChain
from codesign.solvers.fatrop.layout import StageLayout
from codesign.solvers.fatrop.parameters import stage_parameters
from codesign.solvers.fatrop.stage_functions import boundary_stage, final_stage, interval_stage
from codesign.solvers.fatrop.stage_nlp import StageKinds, StageNlp

Vector = npt.NDArray[np.float64]


class StageCodesign(StageChain):
    """The co-design NLP of one set of tasks as a stage chain (the state carries gamma)."""

    cache = SolverCache[CompiledChain](CACHE_SIZE)
    actuation: ParametricActuation

    def __init__(
        self,
        robot: RobotModel,
        tasks: tuple[TaskSpec, ...],
        setup: ProblemSetup,
        actuation: ParametricActuation,
        bounds: DesignBounds,
    ) -> None:
        layout = StageLayout(
            robot.nv,
            len(tasks),
            setup.transcription.points,
            setup.solver.stage_intervals,
            limited=int(robot.limited_joints.size),
        )
        super().__init__(robot, tasks, setup, layout, actuation=actuation, bounds=bounds)

    def stage_kinds(self) -> StageKinds:
        transcription = self.setup.transcription
        lengths = sorted(set(self.layout.segments), reverse=True)
        return StageKinds(
            tuple(
                (steps, interval_stage(self.robot, self.actuation, transcription, steps))
                for steps in lengths
            ),
            boundary_stage(self.robot),
            final_stage(self.robot),
        )

    def parameters(
        self,
        nlp: StageNlp,
        description: ProblemDescription,
        scale: Vector,
        objective_scale: float = 1.0,
    ) -> Vector:
        return stage_parameters(nlp, description, scale, objective_scale)

    def start_carried(
        self, x0: Vector, scale: Vector, description: ProblemDescription, task: int
    ) -> None:
        """Every stage's design copy starts at the design guess."""
        x0[self.layout.design(task)] = description.design_guess
        scale[self.layout.design(task)] = description.design_scale

    def bound_carried(self, lower: Vector, upper: Vector, description: ProblemDescription) -> None:
        """gamma bounded once, at the first stage (its copies are chained)."""
        lower[self.layout.design(0)[0]] = description.design_lower
        upper[self.layout.design(0)[0]] = description.design_upper

    def design_vector(self, x: Vector) -> Vector:
        return x[self.layout.design(0)[0]]
