"""Compiled solvers kept per process, one per problem shape, least recently used dropped first.

Building a solver (derivatives, nlpsol set-up) costs far more than solving small problems, and
component selection, studies and multistarts solve the same shape many times.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

from codesign.model.robot import RobotModel
from codesign.ocp.setup import ProblemSetup

Compiled = TypeVar("Compiled")


class SolverCache(Generic[Compiled]):
    """A small thread-safe LRU map from problem-shape keys to compiled solvers."""

    def __init__(self, size: int) -> None:
        self._size = size
        self._entries: OrderedDict[Hashable, Compiled] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Hashable, build: Callable[[], Compiled]) -> Compiled:
        """The solver for `key`, built (outside the lock) on first use."""
        with self._lock:
            if key in self._entries:
                self._entries.move_to_end(key)
                return self._entries[key]
        compiled = build()
        with self._lock:
            self._entries[key] = compiled
            while len(self._entries) > self._size:
                self._entries.popitem(last=False)
        return compiled

    def discard(self, key: Hashable) -> None:
        """Forget the solver of `key` (the next `get` builds a new one)."""
        with self._lock:
            self._entries.pop(key, None)

    def __contains__(self, key: Hashable) -> bool:
        with self._lock:
            return key in self._entries

    def values(self) -> list[Compiled]:
        """The cached solvers, oldest first."""
        with self._lock:
            return list(self._entries.values())


def robot_key(robot: RobotModel) -> tuple:
    """What identifies a robot model in a compiled-solver cache key."""
    try:
        stamp = robot.source.stat().st_mtime_ns
    except OSError:
        stamp = 0
    anchors = tuple(
        (a.parent_joint, tuple(a.translation))
        for a in (*robot.actuator_anchors, robot.payload_anchor)
    )
    return (str(robot.source), stamp, robot.joint_names, anchors)


def shape_key(robot: RobotModel, layout: Hashable, setup: ProblemSetup, actuation: object) -> tuple:
    """Cache key of one problem shape: robot, variable layout, transcription, solver options and
    actuation model. Weights, payload and tasks are NLP parameters, so they are not in it."""
    return (*robot_key(robot), layout, setup.transcription, setup.solver, repr(actuation))
