"""`guarded_call` leaves a call behind that stops iterating or does not answer a stop, and
otherwise returns what the call returns (the call is a real thread blocked without the GIL, as
fatrop's is)."""

from __future__ import annotations

import threading
import time

import pytest

from codesign.solvers.fatrop import stall
from codesign.solvers.fatrop.chain import expected_iteration
from codesign.solvers.fatrop.layout import StageLayout
from codesign.solvers.fatrop.stall import Heartbeat, Stalled, guarded_call


def _never(heartbeat: Heartbeat, release: threading.Event, beats: int = 1):
    def call() -> str:
        for _ in range(beats):
            heartbeat.beat()
        release.wait()  # blocks outside the GIL, as a spinning native call does
        return "late"

    return call


def test_a_call_silent_after_its_first_iteration_is_left_behind(monkeypatch) -> None:
    monkeypatch.setattr(stall, "STALL_FLOOR_SECONDS", 0.3)
    heartbeat, release, left = Heartbeat(), threading.Event(), []
    started = time.perf_counter()
    with pytest.raises(Stalled, match="no iteration for"):
        guarded_call(
            _never(heartbeat, release), heartbeat, lambda: False, print, lambda: left.append(1)
        )
    assert 0.3 <= time.perf_counter() - started < 1.5
    assert left == [1]
    release.set()


def test_a_call_that_has_not_iterated_yet_is_waited_for(monkeypatch) -> None:
    """Before its first iteration a call may be setting up (minutes on large chains)."""
    monkeypatch.setattr(stall, "STALL_FLOOR_SECONDS", 0.1)
    heartbeat, release = Heartbeat(), threading.Event()
    threading.Timer(0.6, release.set).start()
    result = guarded_call(
        _never(heartbeat, release, beats=0), heartbeat, lambda: False, print, lambda: None
    )
    assert result == "late"


def test_the_stall_limit_grows_with_the_longest_gap_between_iterations(monkeypatch) -> None:
    monkeypatch.setattr(stall, "STALL_FLOOR_SECONDS", 0.15)
    heartbeat = Heartbeat()

    def slow_iterations() -> str:
        for _ in range(3):
            heartbeat.beat()
            time.sleep(0.1)
        time.sleep(0.3)  # over the floor, within 20 x the 0.1 s gaps
        return "done"

    assert guarded_call(slow_iterations, heartbeat, lambda: False, print, lambda: None) == "done"


def test_a_stop_the_call_does_not_answer_is_left_behind_within_the_grace(monkeypatch) -> None:
    monkeypatch.setattr(stall, "STOP_GRACE_SECONDS", 0.2)
    heartbeat, release, left = Heartbeat(), threading.Event(), []
    started = time.perf_counter()
    with pytest.raises(Stalled, match="did not answer a stop"):
        guarded_call(
            _never(heartbeat, release), heartbeat, lambda: True, print, lambda: left.append(1)
        )
    assert time.perf_counter() - started < 1.0 and left == [1]
    release.set()


def test_results_and_errors_of_the_call_come_back() -> None:
    heartbeat = Heartbeat()
    assert guarded_call(lambda: 42, heartbeat, lambda: False, print, lambda: None) == 42

    def failing() -> None:
        raise RuntimeError("fatrop: error: gate")

    with pytest.raises(RuntimeError, match="gate"):
        guarded_call(failing, heartbeat, lambda: False, print, lambda: None)


def test_the_silence_taken_as_a_stall_scales_with_the_chain() -> None:
    """100 expected iterations, at least 2 s: a one-task arm6 chain is called stalled after
    2 s, a 20-task arm6 co-design chain (about 0.2 s an iteration measured) after about 13 s."""
    one_task = expected_iteration(StageLayout(6, 1, 25, carried=0))
    codesign = expected_iteration(StageLayout(6, 20, 35))
    assert one_task < 0.01 < 0.05 < codesign < 0.3
    assert Heartbeat(one_task).stall_seconds() == stall.STALL_FLOOR_SECONDS
    assert Heartbeat(codesign).stall_seconds() == pytest.approx(100 * codesign)
    beating = Heartbeat(codesign)
    beating.beat()
    beating.beat()
    beating.restart()  # the next call on the same chain
    assert beating.beats == 0 and beating.longest_gap == 0.0
    assert beating.stall_seconds() == pytest.approx(100 * codesign)
