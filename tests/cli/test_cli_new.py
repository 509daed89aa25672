"""`codesign-tui new ROBOT.urdf [-o SESSION]`: the command's wiring, its refusals, and (slow) the
written sessions of two public arms run through the whole batch pipeline as they stand."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from app.cli import run
from app.exit_codes import ExitCode
from sessions.toml_io import load_session
from tests.cli.test_cli import Result, assert_one_line_error
from tests.helpers import example_robot_data_dir

ROOT = Path(__file__).parents[2]
UR3 = "ur_description/urdf/ur3_robot.urdf"
Z1 = "z1_description/urdf/z1.urdf"


@pytest.fixture
def cli(capsys: pytest.CaptureFixture[str]) -> Callable[..., Result]:
    """Run `codesign-tui ARGS...` in-process: its exit code, stdout and stderr."""

    def invoke(*args: str | Path) -> Result:
        code = run([str(arg) for arg in args])
        captured = capsys.readouterr()
        return Result(code, captured.out, captured.err)

    return invoke


def robot_urdf(relative: str) -> Path:
    root = example_robot_data_dir()
    assert root is not None, "example-robot-data (a test dependency) is not installed"
    return root / relative


def test_new_writes_a_session_and_says_how_to_run_it(
    cli: Callable[..., Result], tmp_path: Path
) -> None:
    target = tmp_path / "ur3.toml"
    done = cli("new", robot_urdf(UR3), "-o", target)
    assert done.code == ExitCode.OK, done.stderr
    assert done.stdout.startswith(f"wrote {target}: 6 joints, payload at tool0, families ")
    assert done.stdout.rstrip().endswith(f"codesign-tui --batch {target}")
    assert load_session(target).robot.payload_frame == "tool0"


def test_new_without_output_writes_next_to_the_current_folder(
    cli: Callable[..., Result],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    done = cli("new", robot_urdf(UR3))
    assert done.code == ExitCode.OK, done.stderr
    assert (tmp_path / "ur3_robot.toml").is_file()


def test_new_refuses_a_legged_robot_in_one_line(cli: Callable[..., Result], tmp_path: Path) -> None:
    target = tmp_path / "solo.toml"
    done = cli("new", robot_urdf("solo_description/robots/solo12.urdf"), "-o", target)
    assert done.code == ExitCode.BAD_INPUT
    assert_one_line_error(done, "legged, floating-base robot", "robot.locked_joints = [")
    assert "load_robot" not in done.stderr, "the session's key, not the engine's argument"
    assert not target.exists()


def test_new_keeps_an_existing_file(cli: Callable[..., Result], tmp_path: Path) -> None:
    target = tmp_path / "ur3.toml"
    target.write_text("mine", encoding="utf-8")
    done = cli("new", robot_urdf(UR3), "-o", target)
    assert done.code == ExitCode.BAD_INPUT
    assert_one_line_error(done, "already exists", "--force")
    assert target.read_text(encoding="utf-8") == "mine"


@pytest.mark.slow  # the whole pipeline on a 6-DoF arm: 3 to 10 minutes on 2 loaded cores
@pytest.mark.parametrize("relative", [UR3, Z1], ids=["ur3", "z1"])
def test_a_new_session_runs_the_batch_as_written(relative: str, tmp_path: Path) -> None:
    session = tmp_path / "arm.toml"
    command = [sys.executable, "-m", "app"]
    written = subprocess.run(
        [*command, "new", str(robot_urdf(relative)), "-o", str(session)],
        capture_output=True, text=True, check=False, timeout=120, cwd=ROOT,
    )  # fmt: skip
    assert written.returncode == ExitCode.OK, written.stderr
    done = subprocess.run(
        [*command, "--batch", str(session), "--tasks", "3", "--points", "12", "-q",
         "--out", str(tmp_path / "out")],
        capture_output=True, text=True, check=False, timeout=1800, cwd=ROOT,
    )  # fmt: skip
    assert done.returncode == ExitCode.OK, done.stderr
    assert (tmp_path / "out" / "summary.json").is_file()
