"""The engine's errors, from the shared base in `catalogues.errors` (re-exported here).

Non-convergence is a solve status, not an error: these are for bad input, missing files and a
broken environment.
"""

from __future__ import annotations

from catalogues.errors import CatalogueError, CodesignError

__all__ = [
    "CatalogueError",
    "CodesignError",
    "EnvironmentProblem",
    "OutOfReachError",
    "RobotModelError",
    "SelectionError",
    "TaskError",
]


class RobotModelError(CodesignError, ValueError):
    """The URDF cannot be used: missing, malformed, or outside what the method supports."""


class TaskError(CodesignError, ValueError):
    """A task or a problem setting is invalid (out of limits, unreachable, bad weight)."""


class SelectionError(CodesignError, ValueError):
    """Component selection cannot proceed (e.g. no catalogue part near the optimum)."""


class OutOfReachError(CatalogueError):
    """A joint needs more torque than the strongest actuator the chosen catalogue offers
    (`codesign.selection.reach`): the session's catalogue choice is bad input, not a solver
    failure."""


class EnvironmentProblem(CodesignError, RuntimeError):
    """A dependency or the machine itself is not usable (missing solver, no cores...)."""
