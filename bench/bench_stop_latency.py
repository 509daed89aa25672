"""Benchmark: how long a batch run takes to exit after Ctrl-C, phase by phase.

    nice -n 19 python bench/bench_stop_latency.py [--runs 1] [--signal SIGINT]

For each phase (the C compile, forced by a fresh CODESIGN_CACHE_DIR; the fatrop solver build,
fresh cache and CODESIGN_NATIVE=0; the co-design's iterations; the selection; the closed-loop
simulation; a w_t study) a whole `python -m app --batch` process of this checkout is started on
a small session (the bundled quick session, or its monolithic copy for the build and iterate
phases), the signal is sent `delay` s after the phase's line appears on stderr, and the time
until the process has exited is measured (and until no process of its group is left). Once
alone, once with one CPU-bound process (`yes`) beside it. Prints a markdown table.

The phase column is checked: "last line" is the last stderr line before the signal, so a phase
that ended before the signal shows. The machine is shared: run it niced, at a quiet moment.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
QUICK = ROOT / "sessions" / "defaults" / "quick.toml"
RUN_TIMEOUT_S = 240.0
GROUP_DEADLINE_S = 5.0


@dataclass(frozen=True)
class Phase:
    name: str
    trigger: str
    """A stderr line containing this starts the phase."""
    args: tuple[str, ...]
    delay: float = 0.5
    """s after the trigger line before the signal."""
    monolithic: bool = False
    fresh_cache: bool = False
    env: dict[str, str] = field(default_factory=dict)


PHASES = (
    Phase(
        "C compile",
        "compiling the stage functions",
        ("--skip", "compare,select,simulate"),
        delay=1.0,
        fresh_cache=True,
        env={"CODESIGN_NATIVE": "1"},
    ),
    Phase(
        "solver build",
        "building or loading the fatrop solver",
        ("--tasks", "40", "--points", "30", "--skip", "compare,select,simulate"),
        delay=1.0,
        monolithic=True,
        fresh_cache=True,
        env={"CODESIGN_NATIVE": "0"},
    ),
    Phase(
        "iterate",
        "codesign:  iter",
        ("--tasks", "20", "--points", "20", "--skip", "compare,select,simulate"),
        monolithic=True,
    ),
    Phase("selection", "select: started", ("--tasks", "6", "--skip", "compare,simulate"), 0.3),
    Phase("simulation", "simulate: started", ("--skip", "compare,select")),
    Phase("study", "study wt: 1/", ("--study", "wt", "--tasks", "8", "--points", "20"), 0.0),
)


@dataclass
class Measured:
    latency: float | None
    """s from the signal to the process's exit; None: the phase was not reached."""
    gone: float | None
    """s from the signal until no process of its group was left."""
    code: int | None
    last_line: str


def measure(phase: Phase, signum: signal.Signals, scratch: Path) -> Measured:
    """One run of `phase`, signalled; in its own folder and process group."""
    folder = Path(tempfile.mkdtemp(prefix="stop-", dir=scratch))
    session = folder / "session.toml"
    text = QUICK.read_text()
    if phase.monolithic:
        text = text.replace('codesign_method = "auto"', 'codesign_method = "monolithic"')
    session.write_text(text)
    env = {**os.environ, "PYTHONPATH": str(ROOT), **phase.env}
    if phase.fresh_cache:
        env["CODESIGN_CACHE_DIR"] = str(folder / "cache")
    command = [sys.executable, "-m", "app", "--batch", str(session), "--out", str(folder / "o")]
    process = subprocess.Popen(
        [*command, *phase.args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        env=env, start_new_session=True,
    )  # fmt: skip
    lines: list[str] = []
    seen = threading.Event()

    def read() -> None:
        assert process.stderr is not None
        for line in process.stderr:
            lines.append(line.rstrip())
            if phase.trigger in line:
                seen.set()
        seen.set()  # ended without the phase: the wait below returns

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        seen.wait(RUN_TIMEOUT_S)
        if process.poll() is not None or not any(phase.trigger in line for line in lines):
            return Measured(None, None, process.poll(), lines[-1] if lines else "")
        time.sleep(phase.delay)
        last = lines[-1] if lines else ""
        if any(_compiling(pid) for pid in _group(process.pid)):
            last += " [a C compiler was running]"
        os.kill(process.pid, signum)
        sent = time.monotonic()
        code = process.wait(RUN_TIMEOUT_S)
        latency = time.monotonic() - sent
        while _group(process.pid) and time.monotonic() - sent < GROUP_DEADLINE_S + latency:
            time.sleep(0.02)
        gone = time.monotonic() - sent
        return Measured(latency, gone, code, last)
    finally:
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        process.wait()
        reader.join(timeout=5)
        shutil.rmtree(folder, ignore_errors=True)


def _group(group: int) -> list[int]:
    """Live processes of process group `group` (from /proc)."""
    members = []
    for entry in Path("/proc").glob("[0-9]*"):
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == group and fields[0] != "Z":
            members.append(int(entry.name))
    return members


def _compiling(pid: int) -> bool:
    """Whether process `pid` is a C compiler (cc, gcc, cc1, as, ld)."""
    try:
        name = Path(f"/proc/{pid}/comm").read_text().strip()
    except OSError:
        return False
    return name in {"cc", "gcc", "cc1", "as", "ld", "collect2"}


def _cell(values: list[Measured]) -> str:
    latencies = [m.latency for m in values if m.latency is not None]
    if not latencies:
        return "not reached"
    worst_gone = max(m.gone for m in values if m.gone is not None)
    text = f"{statistics.median(latencies):.2f} s"
    if len(latencies) > 1:
        text += f" (worst {max(latencies):.2f})"
    return text + f", group gone {worst_gone:.2f} s"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1, help="runs per phase and load")
    parser.add_argument("--signal", default="SIGINT", choices=("SIGINT", "SIGTERM", "SIGHUP"))
    parser.add_argument("--phase", action="append", help="only these phases (by name)")
    args = parser.parse_args()
    signum = signal.Signals[args.signal]
    phases = [p for p in PHASES if not args.phase or p.name in args.phase]
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-stop-") as scratch:
        for phase in phases:
            results: dict[bool, list[Measured]] = {}
            for hogged in (False, True):
                hog = subprocess.Popen(["yes"], stdout=subprocess.DEVNULL) if hogged else None
                try:
                    results[hogged] = [
                        measure(phase, signum, Path(scratch)) for _ in range(args.runs)
                    ]
                finally:
                    if hog is not None:
                        hog.kill()
                        hog.wait()
                for m in results[hogged]:
                    load = "hog" if hogged else "alone"
                    print(f"# {phase.name} ({load}): {m} ", file=sys.stderr, flush=True)
            codes = sorted({m.code for ms in results.values() for m in ms if m.code is not None})
            last = results[False][0].last_line if results[False] else ""
            rows.append((phase.name, _cell(results[False]), _cell(results[True]), codes, last))
    print(f"\n{args.signal}, {args.runs} run(s) per cell, load average {os.getloadavg()[0]:.1f}\n")
    print("| phase | latency alone | latency with a CPU hog | exit code | last line before it |")
    print("|---|---|---|---|---|")
    for name, alone, hogged, codes, last in rows:
        shown = last if len(last) < 90 else last[:40] + "..." + last[-47:]
        print(f"| {name} | {alone} | {hogged} | {', '.join(map(str, codes))} | `{shown}` |")


if __name__ == "__main__":
    main()
