"""Benchmark: the robot matrix end to end, a session from `codesign-tui new` and the whole batch.

    python bench/bench_robot_matrix_batch.py [--robots ur3 z1 ...] [--tasks 3] [--points 12]
        [--timeout 1800] [--markdown]

For each arm (issue 24, item 5) a fresh process runs ``codesign-tui new URDF -o SESSION.toml``
(example-robot-data's URDF; arm6 uses the bundled `arm6_paper` session instead) and then
``codesign-tui --batch SESSION.toml --tasks N --points N``. The table shows the wall time of
`new`, of the batch process, the co-design's rough estimate as the batch printed it before solving
(to hold against the codesign stage's time), and of each pipeline stage as `summary.json` records
it, then the winner (the rank-1 parts per joint, as motor/gearhead part numbers) or the reason
there is none: the stage that stopped and its `reason`, or the batch's last error line. Arms whose
URDF is not installed are listed as such. `bench/bench_robot_matrix.py` is the older, co-design-
only matrix (two tasks on both solvers).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # `tests.robot_matrix`

from tests.robot_matrix import example_robot_data_dir

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = "bundled"
ROBOTS = {
    "arm6": BUNDLED,
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "z1": "z1_description/urdf/z1.urdf",
    "kinova": "kinova_description/robots/kinova.urdf",
    "xarm7": "xarm_description/urdf/xarm7.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "tiago-arm": "tiago_description/robots/tiago.urdf",
}
"""Matrix arm -> URDF under example-robot-data's robots folder (`BUNDLED`: a bundled session)."""
STAGES = ("codesign", "compare", "select", "simulate", "bom")


@dataclass(frozen=True, slots=True)
class Row:
    """One arm's run."""

    robot: str
    new_s: float | None
    batch_s: float | None
    exit_code: int | None
    stages: dict[str, tuple[str, float]]
    """stage -> (status, wall s), from summary.json."""
    outcome: str
    """The winner's parts, or the reason there is none."""
    codesign_estimate: float | None = None
    """The rough co-design time the batch showed before solving, s (against stage codesign)."""
    codesign_revised: float | None = None
    """The whole co-design time the batch first revised from the pace of its outer
    iterations, s ("... M s in all"); None when it printed none."""


def run(command: list[str], timeout: float) -> tuple[int | None, float, str, str]:
    """(exit code or None on timeout, wall s, stdout, stderr) of `command` in the repository.

    The command runs in its own process group, so a timeout ends its worker pool too."""
    started = time.perf_counter()
    process = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
        start_new_session=True,
    )  # fmt: skip
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGTERM)
        process.communicate()
        return None, time.perf_counter() - started, "", "timeout"
    return process.returncode, time.perf_counter() - started, out, err


def last_line(text: str) -> str:
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    return lines[-1] if lines else ""


def outcome_of(summary: dict) -> str:
    """The winner's parts, or the first stage that stopped and why."""
    ranked = summary.get("selection") or []
    if ranked:
        parts = "; ".join(f"{p['motor']}/{p['gearhead']}" for p in ranked[0]["parts"])
        simulation = summary.get("simulation") or {}
        flagged = len(simulation.get("disagreements") or [])
        check = (
            f"; simulation median {simulation.get('energy_rel_error_median', float('nan')):.1%},"
            f" {flagged} flagged"
            if simulation
            else ""
        )
        return f"winner {ranked[0]['cost']:.4g}: {parts}{check}"
    for name in STAGES:
        stage = summary.get("stages", {}).get(name)
        if stage is not None and stage.get("reason"):
            return f"{name} {stage['status']}: {stage['reason']}"
    return f"no winner (status {summary.get('status')})"


def run_robot(name: str, urdf: Path | None, args: argparse.Namespace, folder: Path) -> Row:
    """`new` (unless bundled) and the batch for one arm."""
    app = [sys.executable, "-m", "app"]
    session: str
    new_s = None
    if urdf is None:
        session = "arm6_paper"
    else:
        session = str(folder / f"{name}.toml")
        code, new_s, _, err = run([*app, "new", str(urdf), "-o", session], args.timeout)
        if code != 0:
            return Row(name, new_s, None, code, {}, f"new failed: {last_line(err)}")
    out = folder / f"{name}-out"
    batch = [*app, "--batch", session, "--tasks", str(args.tasks), "--points", str(args.points)]
    code, batch_s, printed, err = run([*batch, "--out", str(out)], args.timeout)
    estimate = _codesign_estimate(printed + err)  # the progress lines go to stderr
    revised = _codesign_revised(printed + err)
    summary_path = out / "summary.json"
    if not summary_path.is_file():
        failed = f"exit {code}: {last_line(err)}"
        return Row(name, new_s, batch_s, code, {}, failed, estimate, revised)
    summary = json.loads(summary_path.read_text(encoding="utf-8"))
    stages = {
        stage: (record["status"], float(record["wall_s"]))
        for stage, record in summary.get("stages", {}).items()
    }
    outcome = outcome_of(summary)
    if code != 0:
        outcome = f"exit {code}: {outcome}; {last_line(err)}"
    return Row(name, new_s, batch_s, code, stages, outcome, estimate, revised)


def _codesign_estimate(printed: str) -> float | None:
    """The rough estimate the batch printed beside the co-design's "solving" line, s."""
    found = re.search(r"codesign: solving.*\(rough estimate (\d+) s\)", printed)
    return float(found.group(1)) if found else None


def _codesign_revised(printed: str) -> float | None:
    """The first whole co-design time the batch revised from its pace, s."""
    found = re.search(r"codesign: about \d+ s left \(pace of .*; (\d+) s in all\)", printed)
    return float(found.group(1)) if found else None


def seconds(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f}"


def print_table(rows: list[Row], markdown: bool) -> None:
    header = ["robot", "new s", "batch s", "exit", "estimate s", "revised s", *STAGES]
    header.append("winner or reason")
    lines = []
    for row in rows:
        cells = [row.robot, seconds(row.new_s), seconds(row.batch_s), str(row.exit_code)]
        cells.append(seconds(row.codesign_estimate))
        cells.append(seconds(row.codesign_revised))
        for stage in STAGES:
            status, wall = row.stages.get(stage, ("-", None))  # type: ignore[arg-type]
            cells.append("-" if wall is None else f"{wall:.1f} {status}")
        cells.append(row.outcome)
        lines.append(cells)
    if markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for cells in lines:
            print("| " + " | ".join(cell.replace("|", "/") for cell in cells) + " |")
        return
    for cells in [header, *lines]:
        print("  ".join(cells))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="*", default=list(ROBOTS), choices=list(ROBOTS))
    parser.add_argument("--tasks", type=int, default=3)
    parser.add_argument("--points", type=int, default=12)
    parser.add_argument("--timeout", type=float, default=1800.0, help="per process, s")
    parser.add_argument("--keep", type=Path, default=None, help="folder to keep sessions in")
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args()
    robots_dir = example_robot_data_dir()
    print(f"load average {os.getloadavg()[0]:.1f}; --tasks {args.tasks} --points {args.points}")
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.keep or Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        for name in args.robots:
            relative = ROBOTS[name]
            urdf = None if relative == BUNDLED else (robots_dir or Path("/missing")) / relative
            if urdf is not None and not urdf.is_file():
                rows.append(Row(name, None, None, None, {}, f"URDF not installed: {relative}"))
                continue
            rows.append(run_robot(name, urdf, args, folder))
            print(f"{name}: {rows[-1]}", file=sys.stderr, flush=True)
    print_table(rows, args.markdown)


if __name__ == "__main__":
    main()
