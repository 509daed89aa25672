"""Wall time of the default batch run, stage by stage, each repeat a whole fresh process.

    python bench/bench_batch.py --repeats 3 [--workers N] [-- extra codesign-tui options]

Runs `python -m app --batch --out <temporary folder>` `--repeats` times and prints, per stage,
the median wall time (from summary.json) and its share of the whole process's median wall time;
the CPU time of the process and its workers; the machine's load average before each run (other
work on the machine slows every figure); and the figures a speed change must not move: Table I's
mean energies, the winner's parts and total cost.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine_info import cpu_model

STAGES = ("codesign", "compare", "select", "simulate", "bom")


def run_once(extra: list[str]) -> dict[str, object]:
    """One batch run in a child process: its wall and CPU time and its summary.json."""
    with tempfile.TemporaryDirectory() as folder:
        load = os.getloadavg()[0]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        started = time.perf_counter()
        command = [sys.executable, "-m", "app", "--batch", "--out", folder, *extra]
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - started
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        summary = json.loads((Path(folder) / "summary.json").read_text(encoding="utf-8"))
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "load": load, "summary": summary}


def guard(summary: dict) -> str:
    """Table I's mean energies and the winner's parts and total cost, as printed figures."""
    energies = "/".join(f"{case['energy_J']:.4g}" for case in summary["cases"].values())
    winner = summary["selection"][0]
    parts = ", ".join(f"{p['motor']}+{p['gearhead']}" for p in winner["parts"])
    return f"Table I energies {energies} J; winner {parts}, total cost {winner['cost']:.4g}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workers", type=int, help="worker processes (default: one per core)")
    parser.add_argument("extra", nargs="*", help="more codesign-tui options, after --")
    args = parser.parse_args()
    extra = [*(["--workers", str(args.workers)] if args.workers else []), *args.extra]
    print(f"{cpu_model()}, {os.cpu_count()} cores", flush=True)
    runs = []
    for repeat in range(args.repeats):
        run = run_once(extra)
        stages = run["summary"]["stages"]
        times = ", ".join(f"{name} {stages[name]['wall_s']:.1f}" for name in STAGES)
        print(
            f"run {repeat + 1}: {run['wall_s']:.1f} s wall, {run['cpu_s']:.1f} s CPU, "
            f"load {run['load']:.1f} before ({times} s)",
            flush=True,
        )
        runs.append(run)
    wall = statistics.median(run["wall_s"] for run in runs)
    cpu = statistics.median(run["cpu_s"] for run in runs)
    print(f"median: {wall:.1f} s wall, {cpu:.1f} s CPU (process and its workers)")
    for name in STAGES:
        times = [run["summary"]["stages"][name]["wall_s"] for run in runs]
        share = statistics.median(times)
        print(f"  {name:9s} {share:6.2f} s  {100 * share / wall:4.1f} %")
    start_up = wall - sum(
        statistics.median(run["summary"]["stages"][name]["wall_s"] for run in runs)
        for name in STAGES
    )
    share = 100 * start_up / wall
    print(f"  {'other':9s} {start_up:6.2f} s  {share:4.1f} %  (start-up, inputs, output files)")
    print(guard(runs[-1]["summary"]))


if __name__ == "__main__":
    main()
