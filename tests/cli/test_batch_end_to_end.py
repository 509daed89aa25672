"""Real `codesign-tui --batch` runs in a subprocess on the bundled quick session (3 tasks, 12
points): one complete run checked against the summary.json contract and the store, and one
interrupted with SIGINT after its first stage.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from app.exit_codes import ExitCode
from sessions import RunStatus, load_session, open_store, save_session
from sessions.runs.batch_outputs import BOM_FILE, RANKING_FILE, SUMMARY_FILE
from sessions.toml_io import DEFAULTS_DIR

QUICK = DEFAULTS_DIR / "quick.toml"
CASES = {"baseline", "baseline_to", "codesign", "single_task"}
SUMMARY_KEYS = {
    "schema_version",
    "session",
    "robot",
    "status",
    "tasks",
    "points",
    "stages",
    "software",
    "run_id",
    "store",
}
"""Keys every summary has; stage outputs (cases, design, ...) come on top when they ran."""
USABLE = {"converged", "acceptable"}
TIMEOUT_S = 60.0


def command(*args: str | Path) -> list[str]:
    """The installed console script (as users run it) with `args`."""
    script = shutil.which("codesign-tui", path=str(Path(sys.executable).parent))
    launcher = [script] if script else [sys.executable, "-c", "from app.cli import main; main()"]
    return [*launcher, *(str(arg) for arg in args)]


@dataclasses.dataclass
class Interrupted:
    """A batch run that got SIGINT: exit code, outputs, and seconds from SIGINT to exit."""

    returncode: int
    stdout: str
    stderr: str
    stopped_after: float


def interrupt_when(args: list[str], ready: Callable[[str], bool]) -> Interrupted:
    """Run `args`, send SIGINT once a stderr line satisfies `ready`, and wait for the exit."""
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    watchdog = threading.Timer(TIMEOUT_S, process.kill)
    watchdog.start()
    try:
        assert process.stderr is not None
        seen = []
        for line in process.stderr:
            seen.append(line)
            if ready(line):
                break
        sent = time.monotonic()
        os.kill(process.pid, signal.SIGINT)
        stdout, rest = process.communicate(timeout=TIMEOUT_S)
        stopped_after = time.monotonic() - sent
    finally:
        watchdog.cancel()
    return Interrupted(process.returncode, stdout, "".join(seen) + rest, stopped_after)


def test_quick_batch_run_writes_the_summary_and_the_store(tmp_path: Path) -> None:
    out = tmp_path / "results"
    done = subprocess.run(
        command("--batch", QUICK, "--out", out, "--workers", "2"),
        capture_output=True,
        text=True,
        check=False,
        timeout=TIMEOUT_S,
    )
    assert done.returncode == ExitCode.OK, done.stderr
    assert "Traceback" not in done.stderr
    assert "codesign: started" in done.stderr
    assert "Table I" in done.stdout and "Table II" in done.stdout
    summary = json.loads((out / SUMMARY_FILE).read_text(encoding="utf-8"))
    assert SUMMARY_KEYS <= set(summary)
    assert summary["schema_version"] == 1
    assert (summary["robot"], summary["tasks"], summary["points"]) == ("arm3", 3, 12)
    assert summary["status"] == "finished"
    assert set(summary["cases"]) == CASES
    for case in summary["cases"].values():
        assert {"energy_J", "duration_s", "cost", "missed", "cost_on_target"} <= set(case)
        assert case["energy_J"] > 0 and case["duration_s"] > 0
        assert case["missed"] == len(case["missed_tasks"])
        split = case["energy_split_J"]
        assert abs(split["total"] - case["energy_J"]) < 1e-12
        assert len(split["per_task"]) == 3
    assert isinstance(summary["warnings"], list)
    assert "Energy split" in done.stdout
    assert [row["joint"] for row in summary["design"]] == [
        "base_yaw",
        "shoulder_pitch",
        "elbow_pitch",
    ]
    assert all(row["motor_mass_kg"] > 0 and row["gear_ratio"] >= 1 for row in summary["design"])
    assert summary["stages"]["codesign"]["status"] in USABLE
    assert summary["stages"]["codesign"]["iterations"] > 0
    assert summary["stages"]["compare"]["status"] == "finished"
    assert summary["checks"]["max_dynamics_residual_Nm"] < 1e-6
    _check_thermal_and_margins(summary, done.stdout)
    assert (out / RANKING_FILE).exists() == ("selection" in summary)
    assert (out / BOM_FILE).exists() == ("bom" in summary["stages"])
    store_path = Path(summary["store"])
    assert store_path == out / "quick.sqlite"
    with open_store(store_path) as store:
        stored = store.load_run(summary["run_id"], arrays=False)
    assert stored.info.status is RunStatus.FINISHED
    assert [stage.name for stage in stored.stages] == list(summary["stages"])


CHECKS = {
    "gearhead peak torque", "gearhead continuous torque", "gearhead input speed", "motor speed",
    "motor peak torque", "motor power", "motor voltage", "winding temperature",
}  # fmt: skip


def _check_thermal_and_margins(summary: dict, stdout: str) -> None:
    """Every joint of the co-design and of every ranked candidate has a winding temperature
    between the ambient and the motor's maximum, and a margin for every check; ranked candidates
    are within every limit."""
    for row in summary["design"]:
        thermal = row["winding_temperature"]
        assert 25.0 < thermal["steady_C"] <= thermal["peak_C"] < thermal["max_C"]
        assert thermal["reference_motor"]
    for candidate in summary["selection"]:
        for part in candidate["parts"]:
            assert set(part["margins_pct"]) == CHECKS
            assert all(v is None or v >= -0.1 for v in part["margins_pct"].values())
            thermal = part["winding_temperature"]
            assert part["margins_pct"]["winding temperature"] == thermal["margin_pct"]
            share = (thermal["max_C"] - thermal["peak_C"]) / (thermal["max_C"] - 25.0)
            assert thermal["margin_pct"] == pytest.approx(100.0 * share)
    checks = summary["selection_checks"]
    assert checks["ambient_temperature_C"] == 25.0 and checks["screened"]
    assert "Winner: winding temperature at 25 °C ambient and margins" in stdout
    assert "Co-design winding temperature" in stdout


def test_sigint_after_the_first_stage_cancels_the_run_and_keeps_that_stage(
    tmp_path: Path,
) -> None:
    run = interrupt_when(
        command("--batch", QUICK, "--out", tmp_path, "--workers", "1"),
        lambda line: line.startswith("codesign: ") and " in " in line,  # "converged in 1 s"
    )
    stdout, stderr = run.stdout, run.stderr
    if run.returncode == ExitCode.OK:
        pytest.fail(f"the run finished before SIGINT reached it:\n{stderr}")
    assert run.returncode == ExitCode.INTERRUPTED, stderr
    assert "Traceback" not in stderr
    assert stderr.splitlines()[-1].startswith("interrupted: ")
    with open_store(tmp_path / "quick.sqlite") as store:
        (info,) = store.list_runs()
        stored = store.load_run(info.run_id, arrays=False)
    assert info.status is RunStatus.CANCELLED
    assert stored.stage("codesign").status in USABLE
    assert all(stage.status != "finished" for stage in stored.stages if stage.name != "codesign")
    summary = json.loads((tmp_path / SUMMARY_FILE).read_text(encoding="utf-8"))
    assert summary["status"] == "cancelled"
    assert "Table II" in stdout


def test_study_batch_writes_its_csv_and_reuses_points_on_rerun(tmp_path: Path) -> None:
    session = tmp_path / "quick.toml"
    shutil.copy(DEFAULTS_DIR / "quick.toml", session)
    args = command("--batch", session, "--tasks", "1", "--study", "wt", "--out", tmp_path, "-q")
    first = subprocess.run(args, capture_output=True, text=True, timeout=300, check=False)
    assert first.returncode == ExitCode.OK, first.stderr
    lines = (tmp_path / "study_wt.csv").read_text(encoding="utf-8").splitlines()
    assert len(lines) == 1 + 11  # header + the default 11 log-spaced values of w_t
    assert all(line.endswith(",no") for line in lines[1:])
    again = subprocess.run(args, capture_output=True, text=True, timeout=300, check=False)
    assert again.returncode == ExitCode.OK, again.stderr
    rerun = (tmp_path / "study_wt.csv").read_text(encoding="utf-8").splitlines()
    assert all(line.endswith(",yes") for line in rerun[1:])


def test_sigint_stops_a_fatrop_solve_that_cannot_converge_within_2_s(tmp_path: Path) -> None:
    """tol = acceptable_tol = 1e-30: fatrop would iterate until max_iter (1e6)."""
    spec = load_session(QUICK)
    solver = dataclasses.replace(spec.solver, tol=1e-30, acceptable_tol=1e-30, max_iter=1000000)
    session = tmp_path / "stuck.toml"
    save_session(dataclasses.replace(spec, solver=solver), session)

    def deep_in_the_solve(line: str) -> bool:
        words = line.split()  # an iteration line: "codesign:    20  1.2e+01 ..."
        return (
            len(words) > 1
            and words[0] == "codesign:"
            and words[1].isdigit()
            and (int(words[1]) >= 20)
        )

    run = interrupt_when(
        command("--batch", session, "--out", tmp_path, "--workers", "1"), deep_in_the_solve
    )
    stderr, stopped_after = run.stderr, run.stopped_after
    assert run.returncode == ExitCode.INTERRUPTED, stderr
    assert stopped_after < 2.0, f"took {stopped_after:.2f} s to stop:\n{stderr}"
    assert "Traceback" not in stderr
    with open_store(tmp_path / "stuck.sqlite") as store:
        (info,) = store.list_runs()
        stored = store.load_run(info.run_id, arrays=False)
    assert info.status is RunStatus.CANCELLED
    codesign = stored.stage("codesign")
    assert codesign.status == "cancelled" and codesign.iterations >= 20
    design = codesign.summary["design"]  # the best point is kept
    assert len(design) == 3 and all(row["gear_ratio"] >= 1.0 for row in design)


def test_a_start_too_weak_for_the_tasks_is_a_warning_in_the_summary(tmp_path: Path) -> None:
    """The decomposed co-design from 0.1 kg / 1:1, where no task can be solved: it starts from
    a stronger design and says so in summary.json (and once on stderr)."""
    spec = load_session(QUICK)
    solver = dataclasses.replace(spec.solver, codesign_method="decomposed")
    design = dataclasses.replace(spec.design, initial_motor_mass=0.1, initial_gear_ratio=1.0)
    session = tmp_path / "weak.toml"
    save_session(dataclasses.replace(spec, solver=solver, design=design), session)
    done = subprocess.run(
        command("--batch", session, "--out", tmp_path, "--workers", "1", "--skip",
                "compare,select,simulate"),
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / SUMMARY_FILE).read_text(encoding="utf-8"))
    moved = [w for w in summary["warnings"] if "started from a stronger one" in w]
    assert len(moved) == 1, summary["warnings"]
    assert done.stderr.count("started from a stronger one") == 1
