"""Table I / II side by side for session variants (friction models, gear limits), one batch each.

    python bench/bench_models.py conservative:catalogue.friction_model=conservative \
        efficiency:catalogue.friction_model=efficiency [--session arm3_paper] [--skip STAGES]

Each argument is ``label:section.key=value[,section.key=value...]``: the bundled session (or
`--session`) with those keys changed, run as a whole process (`python -m app --batch`). Prints,
per variant: Table I's mean energies and costs (baseline, baseline + TO, co-design, single
task), the TO cut and the co-design's further cuts in energy and duration, the design per joint,
the co-design's energy split, its iterations and wall time, the winner and its total cost (or
why there is none), and which of the paper's findings hold (F1: TO cuts energy by more than
50 %; F2: co-design cuts energy and duration further; F3: the single-task designs within 5 % of
the multi-task cost; F4: a heavy low-ratio base and shoulder with a light high-ratio elbow).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine_info import cpu_model

from sessions import default_session, dump_session

CASES = ("baseline", "baseline_to", "codesign", "single_task")


def variant_session(base: str, assignments: str) -> str:
    """The TOML text of session `base` with ``section.key=value`` assignments applied (values
    converted to the type of the key's current value)."""
    spec = default_session(base)
    for assignment in filter(None, assignments.split(",")):
        path, _, text = assignment.partition("=")
        section_name, _, key = path.strip().partition(".")
        section = getattr(spec, section_name)
        current = getattr(section, key)
        value: object = text.strip()
        if isinstance(current, bool):
            value = value in ("1", "true", "yes")
        elif isinstance(current, int | float):
            value = type(current)(float(text)) if isinstance(current, float) else int(text)
        spec = dataclasses.replace(
            spec, **{section_name: dataclasses.replace(section, **{key: value})}
        )
    return dump_session(spec)


def run_variant(label: str, text: str, skip: str) -> dict:
    """One batch run of the session `text`; its summary.json and wall time."""
    with tempfile.TemporaryDirectory() as folder:
        session = Path(folder) / f"{label}.toml"
        session.write_text(text, encoding="utf-8")
        out = Path(folder) / "out"
        command = [sys.executable, "-m", "app", "--batch", str(session), "--out", str(out), "-q"]
        command += ["--skip", skip] if skip else []
        started = time.perf_counter()
        done = subprocess.run(command, capture_output=True, text=True)
        wall = time.perf_counter() - started
        summary_path = out / "summary.json"
        summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    return {"wall_s": wall, "exit": done.returncode, "summary": summary, "stderr": done.stderr}


def findings(cases: dict, design: list) -> dict[str, bool]:
    """The paper's findings F1-F4 on one run's Table I and design."""
    energy = {name: cases[name]["energy_J"] for name in CASES if name in cases}
    duration = {name: cases[name]["duration_s"] for name in CASES if name in cases}
    cost = {name: cases[name]["cost"] for name in CASES if name in cases}
    held: dict[str, bool] = {}
    if {"baseline", "baseline_to"} <= energy.keys():
        held["F1"] = energy["baseline_to"] < 0.5 * energy["baseline"]
    if {"baseline_to", "codesign"} <= energy.keys():
        held["F2"] = (
            energy["codesign"] < energy["baseline_to"]
            and duration["codesign"] <= duration["baseline_to"]
        )
    if {"codesign", "single_task"} <= cost.keys():
        held["F3"] = abs(cost["single_task"] - cost["codesign"]) <= 0.05 * cost["codesign"]
    if len(design) == 3:
        base, shoulder, elbow = design
        held["F4"] = (
            base["motor_mass_kg"] > elbow["motor_mass_kg"]
            and shoulder["motor_mass_kg"] > elbow["motor_mass_kg"]
            and base["gear_ratio"] < elbow["gear_ratio"]
            and shoulder["gear_ratio"] < elbow["gear_ratio"]
        )
    return held


def report(label: str, run: dict, skip: str = "") -> None:
    """Print one variant's figures."""
    summary = run["summary"]
    print(f"\n## {label}: exit {run['exit']}, {run['wall_s']:.1f} s wall")
    if not summary:
        print("  no summary.json:", run["stderr"].strip().splitlines()[-1:])
        return
    cases = summary.get("cases", {})
    for name in CASES:
        if name in cases:
            case = cases[name]
            print(
                f"  {name:12s} energy {case['energy_J']:.4g} J, duration "
                f"{case['duration_s']:.4g} s, cost {case['cost']:.4g}, missed {case['missed']}"
            )
    if {"baseline", "baseline_to", "codesign"} <= cases.keys():
        base, to, cd = (cases[name] for name in ("baseline", "baseline_to", "codesign"))
        print(
            f"  TO cut {100 * (1 - to['energy_J'] / base['energy_J']):.1f} % energy; co-design "
            f"{100 * (1 - cd['energy_J'] / to['energy_J']):.1f} % energy and "
            f"{100 * (1 - cd['duration_s'] / to['duration_s']):.1f} % duration further"
        )
    split = cases.get("codesign", {}).get("energy_split_J")
    if split:
        parts = ", ".join(f"{k} {v:.3g}" for k, v in split.items() if k != "per_task")
        print(f"  co-design energy split J: {parts}")
    design = summary.get("design", [])
    joints = "; ".join(
        f"{d['joint']} {d['motor_mass_kg']:.3g} kg / {d['gear_ratio']:.4g}" for d in design
    )
    print(f"  design: {joints}")
    codesign = summary.get("stages", {}).get("codesign", {})
    print(f"  co-design: {codesign.get('status')}, {codesign.get('iterations')} iterations, "
          f"{codesign.get('wall_s', float('nan')):.1f} s")  # fmt: skip
    selection = summary.get("selection") or []
    if "select" in skip.split(","):
        print("  selection skipped")
    elif selection:
        winner = selection[0]
        parts = ", ".join(f"{p['motor']}+{p['gearhead']}" for p in winner["parts"])
        print(f"  winner {parts}, total cost {winner['cost']:.4g}")
    else:
        checks = json.dumps(summary.get("selection_checks") or {})
        print("  no feasible catalogue design:", checks[:300])
    spread = summary.get("multistart")
    if spread:
        print(
            f"  multistart: {spread['starts']} starts, best {spread['best_cost']:.6g}, worst "
            f"{spread['worst_cost']:.6g} ({100 * (spread['worst_over_best'] - 1):.3f} % apart)"
        )
    held = findings(cases, design)
    print("  findings: " + ", ".join(f"{k} {'holds' if v else 'fails'}" for k, v in held.items()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("variants", nargs="+", help="label:section.key=value[,...]")
    parser.add_argument("--session", default="arm3_paper", help="bundled session to start from")
    parser.add_argument("--skip", default="", help="stages to leave out (as --batch --skip)")
    args = parser.parse_args()
    print(f"{cpu_model()}; session {args.session}", flush=True)
    for variant in args.variants:
        label, _, assignments = variant.partition(":")
        run = run_variant(label, variant_session(args.session, assignments), args.skip)
        report(label, run, args.skip)
        sys.stdout.flush()


if __name__ == "__main__":
    main()
