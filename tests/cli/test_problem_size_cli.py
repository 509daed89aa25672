"""`codesign-tui --batch` refuses problems too large for the machine, at once, as a whole process.

A real subprocess each, so the wall time counted is the user's: interpreter start to exit.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from app.exit_codes import ExitCode

WORKTREE = Path(__file__).parents[2]


@pytest.mark.parametrize("option", ["--points", "--tasks"])
def test_a_huge_size_is_refused_in_one_line_within_seconds_and_out_is_untouched(
    tmp_path: Path, option: str
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    earlier = out / "earlier.txt"
    earlier.write_text("kept\n", encoding="utf-8")
    environment = {**os.environ, "PYTHONPATH": str(WORKTREE)}
    started = time.perf_counter()
    finished = subprocess.run(
        [sys.executable, "-m", "app", "--batch", option, "100000", "--out", str(out)],
        capture_output=True,
        text=True,
        env=environment,
        cwd=tmp_path,
        timeout=60,
    )
    wall = time.perf_counter() - started
    assert finished.returncode == ExitCode.BAD_INPUT, finished.stderr
    lines = finished.stderr.splitlines()
    assert len(lines) == 1, finished.stderr
    assert lines[0].startswith("error: problem too large: ")
    assert "Traceback" not in finished.stderr
    assert "available" in lines[0] and f"lower {option}/" in lines[0]
    assert finished.stdout == ""
    assert wall < 10.0, f"took {wall:.1f} s to refuse"
    assert sorted(p.name for p in out.iterdir()) == ["earlier.txt"]
    assert earlier.read_text(encoding="utf-8") == "kept\n"
    assert list(tmp_path.glob("*.sqlite")) == []


def test_a_study_with_a_too_large_point_is_refused_before_the_store_opens(
    tmp_path: Path,
) -> None:
    out = tmp_path / "out"
    environment = {**os.environ, "PYTHONPATH": str(WORKTREE)}
    command = [sys.executable, "-m", "app", "--batch", "--study", "np", "--tasks", "5000"]
    finished = subprocess.run(
        [*command, "--out", str(out)],
        capture_output=True,
        text=True,
        env=environment,
        cwd=tmp_path,
        timeout=60,
    )
    assert finished.returncode == ExitCode.BAD_INPUT, finished.stderr
    lines = finished.stderr.splitlines()
    assert len(lines) == 1, finished.stderr
    assert lines[0].startswith("error: study np, the point 50: problem too large: ")
    assert not out.exists()
