"""The `codesign-tui` command line: help, inspection commands, bad input, exit codes, wiring.

Commands run in-process through `app.cli.run` (the console script's own entry point, so usage
errors and the subcommand dispatch are covered); stdout and stderr are checked separately.
Only the argument-wiring tests replace `run_pipeline`, and nothing here solves an NLP.
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from app import cli_batch
from app.cli import run
from app.exit_codes import ExitCode, exit_code_for, exit_code_for_run
from catalogues import load_catalogue
from codesign.errors import (
    CatalogueError,
    CodesignError,
    EnvironmentProblem,
    RobotModelError,
    SelectionError,
    TaskError,
)
from codesign.selection.ranking import Candidate, JointParts, SelectionResult
from sessions import RunStatus, open_store
from sessions.errors import SessionError, StoreError
from sessions.runs.batch_outputs import json_ready, ranking_csv
from sessions.runs.inputs import problem_inputs
from sessions.runs.pipeline import PipelineOutcome, Stage
from sessions.runs.report import candidate_rows
from sessions.toml_io import DEFAULTS_DIR, MAX_SESSION_BYTES
from tests.helpers import DATA_DIR

QUICK = DEFAULTS_DIR / "quick.toml"
FIT_NAMES = ("rotor_inertia", "motor_constant", "nominal_power", "nominal_torque", "stall_torque")


@dataclass(frozen=True)
class Result:
    """What one command printed and returned."""

    code: int
    stdout: str
    stderr: str


@pytest.fixture
def cli(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> Any:
    """Run `codesign-tui ARGS...` in-process and return its exit code, stdout and stderr, its
    tables laid out 200 columns wide whatever an earlier test left of the terminal."""
    monkeypatch.setenv("COLUMNS", "200")

    def invoke(*args: str | Path) -> Result:
        code = run([str(arg) for arg in args])
        captured = capsys.readouterr()
        return Result(code, captured.out, captured.err)

    return invoke


def assert_one_line_error(result: Result, *fragments: str) -> None:
    """stderr is exactly one `error: ...` line containing every fragment; stdout is empty."""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    assert "Traceback" not in result.stderr
    for fragment in fragments:
        assert fragment in lines[0]
    assert result.stdout == ""


def quick_session_copy(folder: Path, **replacements: str) -> Path:
    """The bundled quick session copied into `folder`, with text replacements applied."""
    text = QUICK.read_text(encoding="utf-8")
    for old, new in replacements.items():
        assert old in text
        text = text.replace(old, new)
    path = folder / "session.toml"
    path.write_text(text, encoding="utf-8")
    return path


# --- help and inspection -------------------------------------------------------------------


def test_help_documents_exit_codes_and_subcommands(cli: Any) -> None:
    result = cli("--help")
    assert result.code == 0
    assert result.stderr == ""
    for code in ExitCode:
        assert f"  {code.value:>3}  " in result.stdout
    for command in ("catalogue fit", "catalogue list", "runs", "--batch", "--skip", "--out"):
        assert command in result.stdout


def test_catalogue_fit_prints_the_five_fits(cli: Any) -> None:
    result = cli("catalogue", "fit")
    assert result.code == 0, result.stderr
    for name in FIT_NAMES:
        assert name in result.stdout
    assert "R^2" in result.stdout


def test_catalogue_fit_json_and_csv_carry_full_precision(cli: Any) -> None:
    fits = json.loads(cli("catalogue", "fit", "--format", "json").stdout)
    assert [fit["name"] for fit in fits] == list(FIT_NAMES)
    assert all(0.0 <= fit["r_squared"] <= 1.0 and fit["count"] >= 2 for fit in fits)
    lines = cli("catalogue", "fit", "--format", "csv").stdout.splitlines()
    assert lines[0].startswith("name,slope,intercept,r_squared,mass_min,mass_max,count")
    assert len(lines) == 1 + len(FIT_NAMES)
    slope = float(lines[1].split(",")[1])
    assert math.isclose(slope, fits[0]["slope"], rel_tol=1e-15)


def test_catalogue_fit_of_an_unknown_family_is_bad_input(cli: Any) -> None:
    result = cli("catalogue", "fit", "--family", "no such family")
    assert result.code == ExitCode.BAD_INPUT
    assert_one_line_error(result, "--family: unknown motor family 'no such family'", "EC 90 flat")


def test_catalogue_list_filters_by_family(cli: Any) -> None:
    result = cli("catalogue", "list", "motors", "--family", "EC 45 flat", "--format", "json")
    assert result.code == 0, result.stderr
    motors = json.loads(result.stdout)
    assert motors
    assert {motor["family"] for motor in motors} == {"EC 45 flat"}
    gearheads = cli("catalogue", "list", "gearheads", "--family", "GP 52 C").stdout
    assert "GP 52 C" in gearheads and "GP 42 C" not in gearheads


def test_catalogue_without_a_command_shows_its_help(cli: Any) -> None:
    result = cli("catalogue")
    assert result.code == 0
    assert "fit" in result.stdout and "list" in result.stdout


# --- bad input: one line on stderr, exit 2 ---------------------------------------------------


def test_unknown_session_key_names_file_and_key(cli: Any) -> None:
    session = DATA_DIR / "sessions" / "unknown_key.toml"
    result = cli("--batch", session)
    assert result.code == ExitCode.BAD_INPUT
    assert_one_line_error(result, str(session), "weights.w_tt")


def test_nan_weight_names_file_and_key(cli: Any, tmp_path: Path) -> None:
    session = quick_session_copy(tmp_path, **{"w_t = 10.0": "w_t = nan"})
    result = cli("--batch", session)
    assert result.code == ExitCode.BAD_INPUT
    assert_one_line_error(result, str(session), "weights.w_t")


def test_missing_urdf_names_the_key_and_path(cli: Any, tmp_path: Path) -> None:
    session = quick_session_copy(tmp_path, **{'urdf = "arm3"': 'urdf = "missing.urdf"'})
    result = cli("--batch", session)
    assert result.code == ExitCode.BAD_INPUT
    assert_one_line_error(result, "robot.urdf", str(tmp_path / "missing.urdf"))


def test_broken_urdf_names_the_file_and_element(cli: Any, tmp_path: Path) -> None:
    shutil.copy(DATA_DIR / "urdf" / "mass_nan.urdf", tmp_path / "broken.urdf")
    session = quick_session_copy(tmp_path, **{'urdf = "arm3"': 'urdf = "broken.urdf"'})
    result = cli("--batch", session)
    assert result.code == ExitCode.BAD_INPUT
    assert_one_line_error(result, str(tmp_path / "broken.urdf"), "mass")


def test_missing_session_file_is_bad_input(cli: Any, tmp_path: Path) -> None:
    result = cli("--batch", tmp_path / "nowhere.toml")
    assert result.code == ExitCode.BAD_INPUT
    assert_one_line_error(result, "nowhere.toml", "not found")


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (("--batch", "--skip", "codesign,nonsense"), "'nonsense'"),
        (("--batch", "--tasks", "abc"), "--tasks"),
        (("--batch", "--tasks", "0"), "--tasks"),
        (("--batch", "--points", "2"), "--points"),
        (("--batch", "--workers", "0"), "--workers"),
        (("--batch", "--format", "xml"), "--format"),
        (("--no-such-option",), "--no-such-option"),
        (("--out", "somewhere"), "--out"),
        (("catalogue", "list", "resistors"), "resistors"),
    ],
)
def test_usage_errors_are_one_line_and_exit_2(
    cli: Any, args: tuple[str, ...], fragment: str
) -> None:
    result = cli(*args)
    assert result.code == ExitCode.BAD_INPUT
    assert_one_line_error(result, fragment)


# --- the result store --------------------------------------------------------------------------


def test_corrupt_store_exits_4(cli: Any, tmp_path: Path) -> None:
    session = quick_session_copy(tmp_path)
    store = tmp_path / "session.sqlite"
    store.write_bytes(b"this is not an SQLite database, just bytes" * 100)
    result = cli("--batch", session)
    assert result.code == ExitCode.STORE
    assert_one_line_error(result, str(store))
    listed = cli("runs", session)
    assert listed.code == ExitCode.STORE
    assert_one_line_error(listed, str(store))


def test_runs_lists_what_the_store_holds(cli: Any, tmp_path: Path) -> None:
    session = quick_session_copy(tmp_path)
    with open_store(tmp_path / "session.sqlite") as store:
        run_id = store.start_run("schema_version = 1", "arm3-quick", {"python": "3"})
        store.finish_stage(run_id, "codesign", "converged", 1.5, 42, {})
        store.finish_run(run_id, RunStatus.CANCELLED)
    result = cli("runs", session, "--format", "json")
    assert result.code == 0, result.stderr
    (listed,) = json.loads(result.stdout)
    assert listed["run_id"] == run_id
    assert listed["status"] == "cancelled"
    assert listed["stages"] == ["codesign:converged"]
    by_path = cli("runs", tmp_path / "session.sqlite")
    assert by_path.code == 0 and "cancelled" in by_path.stdout


def test_runs_without_a_store_says_so(cli: Any, tmp_path: Path) -> None:
    session = quick_session_copy(tmp_path)
    result = cli("runs", session)
    assert result.code == 0
    assert result.stdout == ""
    assert "no runs yet" in result.stderr
    assert not (tmp_path / "session.sqlite").exists()


# --- exit codes ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("error", "code"),
    [
        (SessionError("x"), ExitCode.BAD_INPUT),
        (RobotModelError("x"), ExitCode.BAD_INPUT),
        (CatalogueError("x"), ExitCode.BAD_INPUT),
        (TaskError("x"), ExitCode.BAD_INPUT),
        (CodesignError("x"), ExitCode.BAD_INPUT),
        (SelectionError("x"), ExitCode.SOLVER_FAILURE),
        (StoreError("x"), ExitCode.STORE),
        (EnvironmentProblem("x"), ExitCode.ENVIRONMENT),
        (KeyboardInterrupt(), ExitCode.INTERRUPTED),
    ],
)
def test_exit_code_for_each_error(error: BaseException, code: ExitCode) -> None:
    assert exit_code_for(error) is code


def test_exit_code_for_a_bug_is_not_guessed() -> None:
    with pytest.raises(TypeError):
        exit_code_for(ZeroDivisionError())


@pytest.mark.parametrize(
    ("status", "usable", "code"),
    [
        (RunStatus.FINISHED, True, ExitCode.OK),
        (RunStatus.FINISHED, None, ExitCode.OK),
        (RunStatus.FINISHED, False, ExitCode.SOLVER_FAILURE),
        (RunStatus.FAILED, True, ExitCode.SOLVER_FAILURE),
        (RunStatus.CANCELLED, True, ExitCode.INTERRUPTED),
    ],
)
def test_exit_code_for_a_run(status: RunStatus, usable: bool | None, code: ExitCode) -> None:
    assert exit_code_for_run(status, codesign_usable=usable) is code


# --- argument wiring (run_pipeline replaced: no solve) ---------------------------------------


@pytest.fixture
def fake_pipeline(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """Replace `run_pipeline` by one that records its arguments and solves nothing."""
    calls: dict[str, Any] = {}

    def fake(spec: Any, **options: Any) -> PipelineOutcome:
        calls.update(options, spec=spec)
        return PipelineOutcome(status=RunStatus.FINISHED, run_id=None, inputs=problem_inputs(spec))

    monkeypatch.setattr(cli_batch, "run_pipeline", fake)
    return calls


def test_overrides_and_options_reach_the_pipeline(
    cli: Any, fake_pipeline: dict[str, Any], tmp_path: Path
) -> None:
    result = cli(
        "--batch", QUICK, "--out", tmp_path, "--tasks", "5", "--points", "7", "--seed", "3",
        "--w-t", "2.5", "--skip", "select,bom", "--skip", "simulate", "--workers", "3",
        "--cluster", "tcp://scheduler:8786", "--format", "json", "-q",
    )  # fmt: skip
    assert result.code == 0, result.stderr
    spec = fake_pipeline["spec"]
    assert spec.tasks.count == 5
    assert spec.tasks.generate.seed == 3
    assert spec.transcription.points == 7
    assert spec.weights.w_t == 2.5
    assert fake_pipeline["skip"] == {Stage.SELECT, Stage.BOM, Stage.SIMULATE}
    assert fake_pipeline["workers"] == 3
    assert fake_pipeline["cluster"] == "tcp://scheduler:8786"
    assert fake_pipeline["store"].path == tmp_path / "quick.sqlite"
    summary = json.loads(result.stdout)
    assert (summary["tasks"], summary["points"]) == (5, 7)
    assert "cases" not in summary and summary["stages"] == {}
    assert json.loads((tmp_path / "summary.json").read_text()) == summary
    assert result.stderr == ""


def test_no_session_means_the_bundled_default_with_its_store_in_out(
    cli: Any, fake_pipeline: dict[str, Any], tmp_path: Path
) -> None:
    result = cli("--batch", "--out", tmp_path / "results", "-q")
    assert result.code == 0, result.stderr
    assert fake_pipeline["spec"].source == DEFAULTS_DIR / "arm3_paper.toml"
    assert fake_pipeline["store"].path == tmp_path / "results" / "arm3_paper.sqlite"
    assert fake_pipeline["skip"] == frozenset()
    assert "Table" not in result.stdout  # nothing ran, so no tables


def test_a_user_session_keeps_its_store_beside_it(
    cli: Any, fake_pipeline: dict[str, Any], tmp_path: Path
) -> None:
    session = quick_session_copy(tmp_path)
    result = cli("--batch", session, "--out", tmp_path / "out", "-q")
    assert result.code == 0, result.stderr
    assert fake_pipeline["store"].path == tmp_path / "session.sqlite"
    assert (tmp_path / "out" / "summary.json").is_file()
    assert not (tmp_path / "out" / "ranking.csv").exists()


def test_importing_the_cli_starts_nothing() -> None:
    probe = (
        "import sys, threading\n"
        "import app.cli\n"
        "print(sorted(m for m in ('textual', 'app.main') if m in sys.modules),"
        " threading.active_count())\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=False, timeout=60
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[] 1"


def test_ranking_csv_and_summary_rows_of_a_selection() -> None:
    catalogue = load_catalogue()
    motor, gearhead = catalogue.motor("597974"), catalogue.gearheads_in_families(["GP 52 C"])[0]
    parts = tuple(JointParts(joint, motor, gearhead) for joint in range(2))
    over = ("hip: peak joint torque 27 N·m exceeds the gearhead's 22.5 N·m by 20 %",)
    candidate = Candidate(rank=1, parts=parts, actuators=(), reoptimised_under_ratings=over)
    selection = SelectionResult((candidate,), (), (), (), wall_time=0.0)
    lines = ranking_csv(selection, ("=hip", "knee")).splitlines()
    header = lines[0].split(",")
    assert header[:5] == [
        "rank",
        "total_cost",
        "mean_energy_J",
        "mean_duration_s",
        "actuator_mass_kg",
    ]
    assert header[5:9] == [
        "'=hip_motor",
        "'=hip_gearhead",
        "'=hip_motor_mass_kg",
        "'=hip_gear_ratio",
    ]
    assert header[-3:] == [
        "reoptimised_under_ratings",
        "ratings_energy_change_J",
        "ratings_duration_change_s",
    ]
    row = next(csv.reader(lines[1:2]))
    assert row[0] == "1" and row[5:7] == ["597974", gearhead.part_number]
    assert row[-3:] == [over[0], "nan", "nan"]  # no result: the cost of the ratings is unknown
    assert float(row[4]) == pytest.approx(2 * (motor.mass + gearhead.mass))
    (entry,) = json_ready(candidate_rows(selection.candidates, ("hip", "knee")))
    assert entry["cost"] is None  # no re-optimisation result: NaN becomes null
    assert entry["reoptimised_under_ratings"] == list(over)
    assert entry["ratings_energy_change_J"] is None and entry["ratings_duration_change_s"] is None
    assert entry["parts"][1] == {
        "joint": "knee",
        "motor": "597974",
        "gearhead": gearhead.part_number,
        "ratio": gearhead.ratio,
    }


def test_skip_accepts_the_single_task_case() -> None:
    from app.cli_batch import parse_skip
    from codesign.studies.compare import Case
    from sessions.runs.pipeline import Stage

    assert parse_skip(["select,single_task"]) == frozenset({Stage.SELECT, Case.SINGLE_TASK})


def test_catalogue_families_lists_families_and_groups_with_counts(cli: Any) -> None:
    result = cli("catalogue", "families", "--format", "json")
    assert result.code == 0, result.stderr
    listing = json.loads(result.stdout)
    groups = {group["name"]: group for group in listing["groups"]}
    assert groups["all"]["rows"] == 660 and groups["DCX"]["windings"] == 136
    assert groups["DCX"]["with_gearhead"] == 0 and groups["EC-i"]["with_gearhead"] == 16
    assert groups["EC flat"]["default"] and not groups["EC-i"]["default"]
    assert len(listing["families"]) == 57
    table = cli("catalogue", "families").stdout
    assert "brushless GP" in table and "GPX" in table


def test_catalogue_fit_each_group_counts_windings_once(cli: Any) -> None:
    result = cli("catalogue", "fit", "--each", "--family", "DCX", "--family", "EC-i")
    assert result.code == 0, result.stderr
    assert "DCX (136 windings of 250 bare motors" in result.stdout
    assert "EC-i (16 windings of 16 bare motors" in result.stdout
    rows = cli("catalogue", "fit", "--each", "--family", "RE", "--format", "csv").stdout
    lines = rows.splitlines()
    assert lines[0].startswith("family,name,slope") and len(lines) == 1 + len(FIT_NAMES)
    assert all(line.startswith("RE,") for line in lines[1:])


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_a_session_path_that_is_no_regular_file_is_refused_at_once(
    cli: Any, tmp_path: Path
) -> None:
    """/dev/zero would be read for ever, a FIFO would wait for a writer for ever."""
    fifo = tmp_path / "session.toml"
    os.mkfifo(fifo)
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * (MAX_SESSION_BYTES + 1))
    for path, reason in (
        (Path("/dev/zero"), "is a character device, not a regular file"),
        (fifo, "is a FIFO (named pipe), not a regular file"),
        (big, "is larger than the 4 MB limit"),
        (tmp_path, "is a folder, not a regular file"),
    ):
        started = time.monotonic()
        result = cli("--batch", path)
        assert time.monotonic() - started < 1.0, f"{path} took long to refuse"
        assert result.code == ExitCode.BAD_INPUT
        assert_one_line_error(result, f"{path}: session file {reason}")
