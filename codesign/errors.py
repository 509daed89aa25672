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
    "TooManyDesignsError",
]


class RobotModelError(CodesignError, ValueError):
    """The URDF cannot be used: missing, malformed, or outside what the method supports."""


class TaskError(CodesignError, ValueError):
    """A task or a problem setting is invalid (out of limits, unreachable, bad weight)."""


class SelectionError(CodesignError, ValueError):
    """Component selection cannot proceed (e.g. no catalogue part near the optimum)."""


class TooManyDesignsError(SelectionError):
    """Component selection refused to start: the catalogue parts around the optimum combine
    into more designs than it may re-optimise (`SelectionSettings.max_designs`). Nothing was
    solved, so this says nothing about whether a feasible design exists."""

    def __init__(
        self, message: str, *, hint: str = "", count: int = 0, limit: int = 0, per_joint: str = ""
    ) -> None:
        super().__init__(message, hint=hint)
        self.count, self.limit = count, limit
        self.per_joint = per_joint
        """Options per joint, as text ("base_yaw: 4, shoulder_pitch: 2")."""

    def __reduce__(self) -> tuple[object, ...]:  # keyword fields survive pickling
        fields = {"hint": self.hint, "count": self.count, "limit": self.limit}
        return (_too_many_designs, (self.message, fields | {"per_joint": self.per_joint}))


def _too_many_designs(message: str, fields: dict[str, object]) -> TooManyDesignsError:
    return TooManyDesignsError(message, **fields)  # type: ignore[arg-type]


class OutOfReachError(CatalogueError):
    """A joint needs more torque than the strongest actuator the chosen catalogue offers
    (`codesign.selection.reach`): the session's catalogue choice is bad input, not a solver
    failure."""


class EnvironmentProblem(CodesignError, RuntimeError):
    """A dependency or the machine itself is not usable (missing solver, no cores...)."""
