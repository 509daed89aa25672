"""The worker pool: workers kept across runs, submission order, streaming, cancel, inline."""

from __future__ import annotations

import itertools
import multiprocessing
import os
import signal
import time
from pathlib import Path

import pytest

from codesign.parallel import WorkerPool, run_units, unit_cancel

WAIT_LIMIT = 20.0
"""Longest a waiting unit waits for its stop, s (a test that needs it has failed)."""


def worker_pid(delay: float) -> int:
    time.sleep(delay)
    return os.getpid()


def echo_after(index: int, delay: float) -> int:
    time.sleep(delay)
    return index


def interrupt_handler() -> object:
    return signal.getsignal(signal.SIGINT)


def wait_for_stop(label: str, started_marker: str = "") -> str:
    """'quick' returns at once; 'wait' returns 'stopped' when the pool tells it to stop.

    A waiting unit touches `started_marker` (when given) so that a test can cancel only once
    a unit is really running; cancelling earlier would drop every waiting unit unstarted.
    """
    if label == "quick":
        return "done"
    if started_marker:
        Path(started_marker).touch()
    cancel = unit_cancel()
    deadline = time.monotonic() + WAIT_LIMIT
    while time.monotonic() < deadline:
        if cancel is not None and cancel():
            return "stopped"
        time.sleep(0.01)
    return "timed out"


@pytest.fixture(scope="module")
def pool() -> WorkerPool:
    with WorkerPool(2) as opened:
        yield opened.start()


def test_workers_start_once_for_every_run(pool: WorkerPool) -> None:
    first = pool.run(worker_pid, [(0.3,), (0.3,)])
    second = pool.run(worker_pid, [(0.3,), (0.3,), (0.3,)])
    assert os.getpid() not in first
    assert len(set(first) | set(second)) == 2  # a pool per run would show 4 processes


def test_results_in_submission_order_as_they_stream(pool: WorkerPool) -> None:
    streamed: list[int] = []
    delays = [0.6, 0.0, 0.3, 0.0]
    results = pool.run(
        echo_after,
        [(i, d) for i, d in enumerate(delays)],
        on_done=lambda index, result: streamed.append(index),
    )
    assert results == [0, 1, 2, 3]
    assert sorted(streamed) == [0, 1, 2, 3] and streamed != [0, 1, 2, 3]


def test_workers_leave_ctrl_c_to_the_parent(pool: WorkerPool) -> None:
    assert set(pool.run(interrupt_handler, [(), ()])) == {signal.SIG_IGN}


def test_cancel_stops_running_units_and_drops_pending_ones(
    pool: WorkerPool, tmp_path: Path
) -> None:
    finished: list[int] = []
    marker = tmp_path / "a unit is waiting"
    labels = ["quick", "wait", "wait", "wait", "wait", "wait"]
    started = time.monotonic()
    results = pool.run(
        wait_for_stop,
        [(label, str(marker)) for label in labels],
        on_done=lambda index, result: finished.append(index),
        cancel=lambda: bool(finished) and marker.exists(),
    )
    assert time.monotonic() - started < WAIT_LIMIT / 2
    assert results[0] == "done" and "stopped" in results and None in results
    assert "timed out" not in results
    again = pool.run(wait_for_stop, [("quick",), ("quick",)])  # the stop is cleared
    assert again == ["done", "done"]


def test_one_worker_runs_in_this_process_with_the_callers_cancel() -> None:
    assert run_units(worker_pid, [(0.0,), (0.0,)], workers=1) == [os.getpid()] * 2
    results = run_units(wait_for_stop, [("wait",)], workers=1, cancel=lambda: True)
    assert results == [None]  # cancelled before it began


def test_inline_unit_sees_the_callers_cancel() -> None:
    calls: list[bool] = []

    def cancel() -> bool:
        calls.append(True)
        return len(calls) > 1  # lets the unit start, then asks it to stop

    assert run_units(wait_for_stop, [("wait",)], workers=1, cancel=cancel) == ["stopped"]


def running_beside(hold: float) -> tuple[float, float, int]:
    """(start, end, pid) of a unit that takes `hold` s."""
    start = time.monotonic()
    time.sleep(hold)
    return start, time.monotonic(), os.getpid()


def test_ahead_batches_leave_one_worker_free_until_collected(pool: WorkerPool) -> None:
    first = pool.submit(running_beside, [(0.2,)] * 2, ahead=True)
    second = pool.submit(running_beside, [(0.2,)] * 2, ahead=True)
    time.sleep(2.0)  # this process "solves" meanwhile: the four units run one at a time
    spans = sorted(first.collect() + second.collect())
    assert all(end <= after[0] + 0.05 for (_, end, _), after in itertools.pairwise(spans))


def test_collecting_an_ahead_batch_sends_the_rest_at_once(pool: WorkerPool) -> None:
    batch = pool.submit(running_beside, [(0.4,)] * 4, ahead=True)
    started = time.monotonic()
    results = batch.collect()
    assert time.monotonic() - started < 1.4  # two at a time once collected, not 4 x 0.4 s
    assert len({pid for _, _, pid in results}) == 2


def test_cancelling_an_ahead_batch_stops_it_and_the_pool_runs_on(pool: WorkerPool) -> None:
    batch = pool.submit(wait_for_stop, [("wait",)] * 3, ahead=True)
    time.sleep(0.3)
    started = time.monotonic()
    batch.cancel()
    assert time.monotonic() - started < WAIT_LIMIT / 2
    assert pool.run(wait_for_stop, [("quick",), ("quick",)]) == ["done", "done"]


def test_an_inline_batch_runs_when_collected() -> None:
    with WorkerPool(1) as inline:
        batch = inline.submit(worker_pid, [(0.0,), (0.0,)], ahead=True)
        assert batch.collect() == [os.getpid()] * 2


def test_a_participating_pool_solves_beside_one_process_fewer() -> None:
    streamed: list[int] = []
    others = {child.pid for child in multiprocessing.active_children()}  # other tests' pools
    with WorkerPool(2, participate=True) as beside:
        results = beside.run(
            echo_pid_after, [(i, 0.2) for i in range(6)], on_done=lambda i, r: streamed.append(i)
        )
        workers = {child.pid for child in multiprocessing.active_children()} - others
    assert [index for index, _ in results] == list(range(6))
    pids = {pid for _, pid in results}
    assert os.getpid() in pids and len(pids) == 2 and len(workers) == 1
    assert sorted(streamed) == list(range(6))


def test_a_participating_pool_passes_a_cancel_to_its_workers() -> None:
    finished: list[int] = []
    with WorkerPool(2, participate=True) as beside:
        started = time.monotonic()
        results = beside.run(
            wait_for_stop,
            [("quick",), ("wait",), ("wait",), ("wait",)],
            on_done=lambda index, result: finished.append(index),
            cancel=lambda: bool(finished),
        )
    assert time.monotonic() - started < WAIT_LIMIT / 2
    assert "timed out" not in results and results[0] == "done"


def echo_pid_after(index: int, delay: float) -> tuple[int, int]:
    time.sleep(delay)
    return index, os.getpid()
