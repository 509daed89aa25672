"""Calibration of the estimate's joint-count factor (`codesign.ocp.size.joint_time_factor`).

    nice -n 19 python bench/bench_estimate_dof.py [--sizes arm3:5x12 arm6:5x12 ...]
    python bench/bench_estimate_dof.py --rows rows.jsonl   # fit again from printed rows

Each size is a whole `python -m app --batch` run of the bundled arm3_paper or arm6_paper
session, set to the monolithic fatrop chain (what the estimate models), co-design stage only,
one worker. The solve time is read from stderr: from the "solving" line (the solver is built or
loaded by then, as for the estimate shown on that line) to the stage's end line; the iterations
from summary.json. Two quantities are fitted, arm6 against arm3:

- per robot, solve s = F + iterations x N_t x N_p x t (relative least squares): the ratio R of
  t fixes the share w of arm3's stage-iteration that grows with the cube of the stage width
  (fatrop's Riccati recursion on n_x + n_u = 5 nv + 1), R = (1 - w) + w (31/16)^3; arm6's F
  against the arm3 fit's fixed term fixes phi in (nv / 3) ** phi;
- the iterations at the same N_t x N_p: their median ratio fixes beta in (nv / 3) ** beta.

Prints one JSON row per size on stderr, then the table (with the estimate before and after) and
the two constants.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULTS = ROOT / "sessions" / "defaults"
SIZES = ("arm3:5x12", "arm3:5x20", "arm3:10x20", "arm6:2x12", "arm6:5x12", "arm6:5x20")
END = re.compile(r"^codesign: [a-z ]+ in [0-9.]+ s")


def measure(robot: str, tasks: int, points: int, folder: Path) -> dict:
    """One batch run's co-design: iterations, solve s, build s and the estimate it printed."""
    session = folder / f"{robot}.toml"
    text = (DEFAULTS / f"{robot}_paper.toml").read_text()
    session.write_text(re.sub(r'codesign_method = "\w+"', 'codesign_method = "monolithic"', text))
    out = folder / f"{robot}-{tasks}x{points}"
    command = [
        sys.executable, "-m", "app", "--batch", str(session), "--out", str(out),
        "--tasks", str(tasks), "--points", str(points),
        "--skip", "compare,select,simulate", "--workers", "1",
    ]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    started = time.monotonic()
    process = subprocess.Popen(
        command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env
    )
    marks: dict[str, float] = {}
    printed = None
    assert process.stderr is not None
    for line in process.stderr:
        now = time.monotonic() - started
        if "building or loading" in line:
            marks.setdefault("build", now)
        elif "solving:" in line:
            marks["solve"] = now
            found = re.search(r"rough estimate (\d+) s", line)
            printed = int(found.group(1)) if found else None
        elif "solve" in marks and END.match(line):
            marks.setdefault("end", now)
    process.wait()
    stage = json.loads((out / "summary.json").read_text())["stages"]["codesign"]
    return {
        "robot": robot,
        "nv": 6 if robot == "arm6" else 3,
        "tasks": tasks,
        "points": points,
        "status": stage["status"],
        "iterations": stage["iterations"],
        "solve_s": marks["end"] - marks["solve"],
        "build_s": marks["solve"] - marks.get("build", marks["solve"]),
        "printed_estimate_s": printed,
    }


def fit(rows: list[dict]) -> tuple[float, float, float]:
    """(RICCATI_SHARE, ITERATION_NV_EXPONENT, FIXED_NV_EXPONENT) from arm6 rows against arm3's
    (`codesign.ocp.time_fit`)."""
    from codesign.ocp.time_fit import Run, fit_joint_constants

    runs = [Run(r["nv"], r["tasks"], r["points"], r["iterations"], r["solve_s"]) for r in rows]
    found = fit_joint_constants(runs)
    print(f"per stage-iteration arm6 / arm3: {found.stage_iteration_ratio:.2f}")
    print(f"iterations arm6 / arm3 at the same size (median): {found.iteration_ratio:.2f}")
    return found.riccati_share, found.iteration_exponent, found.fixed_exponent


def print_table(rows: list[dict]) -> None:
    from codesign.ocp.size import ProblemSize, estimate_size

    print("| robot | N_t | N_p | status | iterations | build s | solve s | ms per stage-iteration"
          " | estimate printed s | estimate now s |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        size = ProblemSize(r["tasks"], r["points"], r["nv"])
        per = 1e3 * r["solve_s"] / (r["iterations"] * r["tasks"] * r["points"])
        print(
            f"| {r['robot']} | {r['tasks']} | {r['points']} | {r['status']} | {r['iterations']}"
            f" | {r['build_s']:.1f} | {r['solve_s']:.1f} | {per:.3f}"
            f" | {r['printed_estimate_s']} | {estimate_size(size).wall_time:.1f} |"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", default=list(SIZES), help="robot:TASKSxPOINTS")
    parser.add_argument("--rows", type=Path, help="fit from JSON rows printed by an earlier run")
    args = parser.parse_args()
    if args.rows is not None:
        rows = [json.loads(line) for line in args.rows.read_text().splitlines() if line.strip()]
    else:
        rows = []
        with tempfile.TemporaryDirectory(prefix="bench-dof-") as scratch:
            for item in args.sizes:
                robot, size = item.split(":")
                tasks, points = (int(n) for n in size.split("x"))
                rows.append(measure(robot, tasks, points, Path(scratch)))
                print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    share, beta, phi = fit(rows)
    print(
        f"RICCATI_SHARE = {share:.2f}, ITERATION_NV_EXPONENT = {beta:.2f}, "
        f"FIXED_NV_EXPONENT = {phi:.2f}\n"
    )
    print_table(rows)


if __name__ == "__main__":
    main()
