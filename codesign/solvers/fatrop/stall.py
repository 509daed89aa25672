"""A fatrop call that stops iterating is left behind, so that its solve can fail over to IPOPT.

fatrop's inertia correction has no ceiling: when no regularisation makes its linear system
solvable, it keeps growing delta_w (to inf) and re-factorising inside one iteration, for ever,
without evaluating a function, so neither the probe nor the cancel gate is ever reached (arm6, a
cold start at a design with an elbow gear ratio of 1: 2,300 factorisations a second, all
indefinite, every function finite; IPOPT solves the same start in 97 iterations, 1.4 s). Nothing
inside the call can end it, but CasADi releases the GIL while it runs: the call runs on a thread
of its own (`guarded_call`) and the caller watches the probe's heartbeat. When no iteration has
come for `Heartbeat.stall_seconds` after the first one, or a stop has gone unanswered for
`STOP_GRACE_SECONDS`, the caller raises `Stalled` and goes on; the thread is lowered to idle
priority (it then only takes CPU nobody else wants) and left to spin until the process ends.
Its compiled solver, whose memory it holds, must not be used again.
"""

from __future__ import annotations

import contextlib
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

STALL_FLOOR_SECONDS = 2.0
"""The shortest silence after the first iteration taken as a stall, whatever the chain (a
small chain iterates in milliseconds; a stalled call never ends)."""

ITERATIONS_OF_SILENCE = 100.0
"""A silence of this many expected iterations (`expected_iteration` of the call) is a stall."""

STALL_FACTOR = 20.0
"""A silence this many times the longest gap between iterations seen so far is a stall too
(whichever of the floors and the factor is longest)."""

STOP_GRACE_SECONDS = 1.0
"""How long a requested stop may go unanswered by the solver before it is left behind."""

_POLL_SECONDS = 0.05


class Stalled(RuntimeError):
    """The solver call was left behind: it stopped iterating, or did not answer a stop."""


@dataclass(slots=True)
class Heartbeat:
    """When the running call last reported an iteration (the probe beats it)."""

    expected_iteration: float = 0.0
    """A rough time of one iteration of the call, s (0: unknown)."""
    beats: int = 0
    last: float = field(default_factory=time.perf_counter)
    longest_gap: float = 0.0

    def restart(self) -> None:
        """A new call begins: no beat yet (the expected iteration stays the chain's)."""
        self.beats, self.last, self.longest_gap = 0, time.perf_counter(), 0.0

    def beat(self) -> None:
        now = time.perf_counter()
        if self.beats:
            self.longest_gap = max(self.longest_gap, now - self.last)
        self.beats, self.last = self.beats + 1, now

    def silence(self) -> float:
        return time.perf_counter() - self.last

    def stall_seconds(self) -> float:
        return max(
            STALL_FLOOR_SECONDS,
            ITERATIONS_OF_SILENCE * self.expected_iteration,
            STALL_FACTOR * self.longest_gap,
        )


def guarded_call(
    call: Callable[[], Any],
    heartbeat: Heartbeat,
    stopping: Callable[[], bool],
    on_interrupt: Callable[[BaseException], None],
    on_left_behind: Callable[[], None],
) -> Any:
    """`call()` on a thread of its own; its result, or its exception re-raised here.

    Raises `Stalled` when, after its first iteration, the call goes `stall_seconds` without one,
    or when `stopping()` has been true for `STOP_GRACE_SECONDS` without the call returning. An
    interrupt (Ctrl-C) while waiting is handed to `on_interrupt` (which asks the solve to stop),
    the call is given the same grace to return, and the interrupt is re-raised. `on_left_behind`
    is called when the call is left running (before raising).
    """
    outcome: dict[str, Any] = {}
    native_id: list[int] = []

    def run() -> None:
        native_id.append(threading.get_native_id())
        try:
            outcome["value"] = call()
        except BaseException as error:  # handed to the waiting thread
            outcome["error"] = error

    worker = threading.Thread(target=run, name="fatrop-call", daemon=True)
    worker.start()
    interrupt: BaseException | None = None
    stop_seen: float | None = None
    while True:
        try:
            worker.join(_POLL_SECONDS)
        except BaseException as error:  # Ctrl-C while waiting: stop the solve, then re-raise
            if interrupt is None:
                interrupt = error
                on_interrupt(error)
            continue
        if not worker.is_alive():
            break
        if stopping() or interrupt is not None:
            stop_seen = time.perf_counter() if stop_seen is None else stop_seen
            if time.perf_counter() - stop_seen > STOP_GRACE_SECONDS:
                _leave_behind(native_id)
                on_left_behind()
                if interrupt is not None:
                    raise interrupt
                raise Stalled(f"the solver did not answer a stop within {STOP_GRACE_SECONDS:g} s")
        elif heartbeat.beats and heartbeat.silence() > heartbeat.stall_seconds():
            _leave_behind(native_id)
            on_left_behind()
            raise Stalled(
                f"no iteration for {heartbeat.silence():.0f} s after iteration "
                f"{heartbeat.beats - 1} (its inertia correction found no regularisation)"
            )
    if interrupt is not None:
        raise interrupt
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]


def _leave_behind(native_id: list[int]) -> None:
    """The spinning thread at idle priority: it keeps a core only while nothing else wants it."""
    if not native_id or not hasattr(os, "sched_setscheduler"):
        return
    with contextlib.suppress(OSError):
        os.sched_setscheduler(native_id[0], os.SCHED_IDLE, os.sched_param(0))
