"""Benchmark: how the app answers during a real 50-task run (Pilot, the app's own child-process
runner, the bundled arm3_paper session: 50 tasks x 35 points).

    flock /work/wt/cpu.lock python bench/bench_run_latency.py [--tasks 50] [--presses 24]

Two runs, each in a fresh solver process (so each builds its fatrop solver):

1. F5, then the time to the first event from the solver process on screen (a stage start or
   phase) and to the first solver iteration; then `--presses` tab switches while the solve
   iterates (time from the key press to the dispatch of the tab switch: median and worst);
   then F6 and the time until the run has ended (cancel while iterating).
2. F5, and F6 one second after the co-design stage started, before its first iteration (while
   its NLP is being built): the time until the run has ended (cancel at NLP construction).

Targets: key to tab switch under 100 ms median and 500 ms worst while solving (until 2026-12-24
a test of the default suite, on a 30-task run; a wall-clock measurement does not belong among
tests run two at a time on a shared machine).

The machine is shared and the numbers move with its load; run it under the cpu lock.
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from machine_info import cpu_model
from textual.message import Message
from textual.pilot import Pilot
from textual.widgets import TabbedContent

from app.main import CodesignApp
from app.messages import RunFinished, RunIterated, RunStageChanged
from sessions import default_session, save_session, with_overrides

KEY_MEDIAN_TARGET_MS = 100.0
KEY_WORST_TARGET_MS = 500.0

SOLVER_EVENTS = tuple(
    cls
    for cls in (
        RunStageChanged,
        getattr(sys.modules["app.messages"], "RunPhaseChanged", None),
        getattr(sys.modules["app.messages"], "RunStageProgressed", None),
    )
    if cls is not None
)


class Stamped:
    """Every message the app handles, with the time it was dispatched."""

    def __init__(self) -> None:
        self.items: list[tuple[float, Message]] = []

    def __call__(self, message: Message) -> None:
        self.items.append((time.perf_counter(), message))

    def first(self, kind: type | tuple[type, ...], since: int = 0) -> float | None:
        return next((t for t, m in self.items[since:] if isinstance(m, kind)), None)


async def until(pilot: Pilot, condition: Callable[[], bool], timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError("waited too long")
        await pilot.pause(0.01)
        await asyncio.sleep(0)


async def run_keys_and_cancel(session: Path, presses: int) -> dict[str, object]:
    stamped = Stamped()
    app = CodesignApp(session)
    async with app.run_test(size=(120, 40), message_hook=stamped) as pilot:
        pressed = time.perf_counter()
        await pilot.press("f5")
        await until(pilot, lambda: stamped.first(RunIterated) is not None, 300)
        first_event = stamped.first(SOLVER_EVENTS)
        first_iteration = stamped.first(RunIterated)
        delays = []
        keys = [("2", "tasks"), ("4", "run"), ("5", "results"), ("4", "run")]
        for index in range(presses):
            key, tab = keys[index % len(keys)]
            mark = len(stamped.items)
            started = time.perf_counter()
            await pilot.press(key)

            def switched(mark: int = mark, tab: str = tab) -> float | None:
                return next(
                    (
                        t
                        for t, m in stamped.items[mark:]
                        if isinstance(m, TabbedContent.TabActivated) and m.pane.id == tab
                    ),
                    None,
                )

            await until(pilot, lambda: switched() is not None, 30)
            delays.append(switched() - started)  # type: ignore[operator]
            await pilot.pause(0.1)
        solving = stamped.first(RunFinished) is None
        cancel_at = time.perf_counter()
        await pilot.press("f6")
        await until(pilot, lambda: stamped.first(RunFinished) is not None, 60)
        ended = stamped.first(RunFinished)
        await app.workers.wait_for_complete()
    return {
        "first_event_s": (first_event or float("nan")) - pressed,
        "first_iteration_s": (first_iteration or float("nan")) - pressed,
        "key_median_ms": 1e3 * statistics.median(delays),
        "key_worst_ms": 1e3 * max(delays),
        "keys": [round(1e3 * d) for d in delays],
        "still_solving": solving,
        "cancel_iterating_s": (ended or float("nan")) - cancel_at,
    }


async def run_cancel_at_build(session: Path) -> dict[str, object]:
    stamped = Stamped()
    app = CodesignApp(session)
    async with app.run_test(size=(120, 40), message_hook=stamped) as pilot:
        await pilot.press("f5")
        await until(pilot, lambda: stamped.first(RunStageChanged) is not None, 120)
        started = stamped.first(RunStageChanged) or time.perf_counter()
        await until(pilot, lambda: time.perf_counter() - started > 1.0, 10)
        before_iteration = stamped.first(RunIterated) is None
        cancel_at = time.perf_counter()
        await pilot.press("f6")
        await until(pilot, lambda: stamped.first(RunFinished) is not None, 120)
        ended = stamped.first(RunFinished) or float("nan")
        await app.workers.wait_for_complete()
    return {"cancel_at_build_s": ended - cancel_at, "before_first_iteration": before_iteration}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=50)
    parser.add_argument("--presses", type=int, default=24)
    arguments = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        session = Path(folder) / "bench.toml"
        save_session(with_overrides(default_session(), tasks=arguments.tasks), session)
        keys = asyncio.run(run_keys_and_cancel(session, arguments.presses))
        build = asyncio.run(run_cancel_at_build(session))
    with open("/proc/loadavg") as load:
        print(f"machine: {cpu_model()}, load average {load.read().split()[:3]}")
    print(f"session: arm3_paper, {arguments.tasks} tasks")
    print(f"F5 -> first solver event on screen: {keys['first_event_s']:.2f} s")
    print(f"F5 -> first solver iteration:       {keys['first_iteration_s']:.2f} s")
    print(
        f"key -> tab switch while solving: median {keys['key_median_ms']:.0f} ms, worst "
        f"{keys['key_worst_ms']:.0f} ms over {len(keys['keys'])} presses {keys['keys']}"
        f"{'' if keys['still_solving'] else ' (the solve ended during the presses!)'}"
    )
    met = (
        keys["key_median_ms"] < KEY_MEDIAN_TARGET_MS  # type: ignore[operator]
        and keys["key_worst_ms"] < KEY_WORST_TARGET_MS  # type: ignore[operator]
    )
    print(
        f"  target median < {KEY_MEDIAN_TARGET_MS:.0f} ms, worst < {KEY_WORST_TARGET_MS:.0f} ms: "
        f"{'met' if met else 'NOT met'}"
    )
    print(f"cancel while iterating -> run ended:  {keys['cancel_iterating_s']:.2f} s")
    print(
        f"cancel at NLP construction -> ended:  {build['cancel_at_build_s']:.2f} s"
        f"{'' if build['before_first_iteration'] else ' (iterations had begun!)'}"
    )


if __name__ == "__main__":
    main()
