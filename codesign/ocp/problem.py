"""The co-design problem as one engine value: what is designed, for which tasks, how.

Front ends (a session, a script) build a `CodesignProblem` once; the engine's solves, the
comparison of the paper's Table I and the multistart take it as it is. It is picklable, so work
units in worker processes receive the problem itself rather than a recipe to rebuild it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from codesign.model.design import Design, DesignBounds, ParametricActuation
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.setup import ProblemSetup


@dataclass(frozen=True, slots=True, eq=False)
class CodesignProblem:
    """A robot, its tasks, the actuation model and the settings of one co-design."""

    robot: RobotModel
    tasks: tuple[TaskSpec, ...]
    actuation: ParametricActuation
    """Actuator parameters as functions of (motor mass, gear ratio), from catalogue fits."""
    initial_design: Design
    bounds: DesignBounds = field(default_factory=DesignBounds)
    setup: ProblemSetup = field(default_factory=ProblemSetup)

    def with_tasks(self, tasks: tuple[TaskSpec, ...]) -> CodesignProblem:
        """The same problem over other tasks (e.g. one task alone)."""
        return dataclasses.replace(self, tasks=tasks)
