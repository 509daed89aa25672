"""A robot the catalogue cannot drive: the batch refuses it with the reason, before any solve."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from app.exit_codes import ExitCode
from sessions import open_store
from tests.unit.test_reach import low_ratio_arm3, ur5_session

ROOT = Path(__file__).resolve().parents[2]


def _batch(*args: str | Path) -> tuple[subprocess.CompletedProcess[str], float]:
    started = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "app", "--batch", *map(str, args)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
        cwd=ROOT,
    )
    return done, time.perf_counter() - started


def test_the_ur5_batch_is_refused_with_the_joint_and_the_shortfall(tmp_path: Path) -> None:
    session = ur5_session(tmp_path)
    done, wall = _batch(session, "--out", tmp_path / "out")
    assert done.returncode == ExitCode.BAD_INPUT, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ur5: 1 joint out of reach"), lines
    assert "shoulder_lift_joint needs" in lines[0] and "45 N·m" in lines[0]
    assert "catalogue.extra_files" in lines[0]
    assert done.stdout == ""
    assert wall < 60.0  # seconds, a whole interpreter start included; measured ~3 s
    store = tmp_path / "ur5.sqlite"
    if store.exists():
        with open_store(store) as opened:
            assert opened.list_runs() == [], "nothing is run or stored"


def test_a_joint_no_pair_inside_the_bounds_holds_is_refused_before_the_codesign(
    tmp_path: Path,
) -> None:
    """Before, this session passed the check, a co-design ran (17 s, infeasible) and the run
    ended with exit 3 and selection skipped; the families' strongest pair (42.88:1) lies outside
    the ratio bounds selection searches."""
    done, wall = _batch(low_ratio_arm3(tmp_path), "--out", tmp_path / "out")
    assert done.returncode == ExitCode.BAD_INPUT, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: arm3: 1 joint out of reach"), lines
    assert "shoulder_pitch needs 26.2 N·m against gravity at task 1 start" in lines[0]
    assert "selection may pick inside the design bounds" in lines[0] and "22.5 N·m" in lines[0]
    assert "widen design.gear_ratio_bounds" in lines[0]
    assert done.stdout == "" and wall < 60.0  # an interpreter start included


@pytest.mark.slow  # solves a UR5 co-design (about 30 s on 2 cores)
def test_skipping_selection_turns_the_refusal_into_a_warning(tmp_path: Path) -> None:
    session = ur5_session(tmp_path, extra="[transcription]\npoints = 6\n")
    done, _ = _batch(session, "--out", tmp_path / "out", "--skip", "compare,select,simulate,bom")
    assert "warning: ur5: 1 joint out of reach" in done.stderr
    assert "the selection is skipped, so the co-design runs" in done.stderr
    assert done.returncode in (ExitCode.OK, ExitCode.SOLVER_FAILURE)  # the co-design ran
