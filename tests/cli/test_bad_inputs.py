"""Bad input to `python -m app --batch`, each run as a whole process: exit code, one stderr line.

Covers catalogue files of a kind the header does not match, unknown motor families and voltages,
an unusable `--out` (found before the first stage, so nothing runs and nothing is stored), two
runs into one `--out`, and a C compiler that fails. Runs that get past the input checks use the
bundled quick session with every stage but the co-design skipped.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from app.exit_codes import ExitCode
from codesign.solvers.native import SCRATCH_PREFIX
from sessions import open_store
from sessions.runs.output_folder import LOCK_FILE
from sessions.toml_io import DEFAULTS_DIR
from tests.helpers import DATA_DIR

QUICK = DEFAULTS_DIR / "quick.toml"
CHEAP = ("--skip", "compare,select,simulate,bom")
TIMEOUT_S = 120.0


def batch(*args: str | Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """`python -m app --batch ARGS...` as a separate process."""
    return subprocess.run(
        [sys.executable, "-m", "app", "--batch", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        check=False,
        env={**os.environ, **(env or {})},
    )


def assert_refused(done: subprocess.CompletedProcess, *fragments: str) -> str:
    """Exit 2 with exactly one `error: ...` line on stderr holding every fragment; nothing run."""
    assert done.returncode == ExitCode.BAD_INPUT, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith("error: ") and "Traceback" not in done.stderr
    for fragment in fragments:
        assert fragment in lines[0]
    assert done.stdout == ""
    return lines[0]


def session_copy(folder: Path, old: str = "", new: str = "") -> Path:
    """The quick session copied into `folder` (its store goes next to it), edited."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "session.toml"
    path.write_text(QUICK.read_text(encoding="utf-8").replace(old, new), encoding="utf-8")
    return path


def test_a_broken_gearhead_file_is_refused_as_a_gearhead_file(tmp_path: Path) -> None:
    text = (DATA_DIR / "catalogues" / "user_gearheads_no_ratio.csv").read_text(encoding="utf-8")
    (tmp_path / "gears.csv").write_text(text.replace("stages,", "stage_count,"))
    session = session_copy(tmp_path, "extra_files = []", 'extra_files = ["gears.csv"]')
    line = assert_refused(batch(session, *CHEAP), "taken as a gearhead file (it has gearhead")
    assert "lacks required column(s) stages" in line
    assert "integrated_electronics" not in line  # not read as a motor file


@pytest.mark.parametrize(
    ("old", "new", "fragments"),
    [
        (
            "motor_families = []",
            'motor_families = ["EC 99 flat"]',
            ("catalogue.motor_families: unknown motor family 'EC 99 flat'", "EC 90 flat, EC 60"),
        ),
        (
            "voltages = []",
            "voltages = [99]",
            ("catalogue.voltages: no motor of the catalogue has a nominal voltage of 99 V", "48"),
        ),
    ],
)
def test_an_unknown_family_or_voltage_names_the_session_key(
    tmp_path: Path, old: str, new: str, fragments: tuple[str, ...]
) -> None:
    session = session_copy(tmp_path, old, new)
    line = assert_refused(batch(session, *CHEAP), str(session), *fragments)
    assert "cannot fit" not in line


def test_an_out_below_a_file_is_refused_before_anything_runs(tmp_path: Path) -> None:
    session = session_copy(tmp_path / "work")
    (tmp_path / "taken").write_text("keep me", encoding="utf-8")
    assert_refused(batch(session, "--out", tmp_path / "taken" / "sub", *CHEAP), "Not a directory")
    assert sorted(p.name for p in session.parent.iterdir()) == ["session.toml"]  # no store
    assert (tmp_path / "taken").read_text(encoding="utf-8") == "keep me"


def test_a_study_checks_its_out_before_the_first_point(tmp_path: Path) -> None:
    session = session_copy(tmp_path / "work")
    (tmp_path / "taken").write_text("keep me", encoding="utf-8")
    args = ("--study", "wt", "--tasks", "1", "--out", tmp_path / "taken" / "sub")
    assert_refused(batch(session, *args), "Not a directory")
    assert sorted(p.name for p in session.parent.iterdir()) == ["session.toml"]  # no store


def test_an_out_that_is_a_file_is_refused(tmp_path: Path) -> None:
    (tmp_path / "taken").write_text("keep me", encoding="utf-8")
    done = batch(QUICK, "--out", tmp_path / "taken", *CHEAP)
    assert done.returncode == ExitCode.BAD_INPUT and len(done.stderr.splitlines()) == 1
    assert "is a file" in done.stderr and "Traceback" not in done.stderr
    assert (tmp_path / "taken").read_text(encoding="utf-8") == "keep me"


@pytest.fixture
def read_only_folder(tmp_path: Path) -> Iterator[Path]:
    """A folder nobody can write into, root included: immutable (chattr +i) when root."""
    folder = tmp_path / "read_only"
    folder.mkdir()
    if os.geteuid() != 0:
        folder.chmod(0o555)
        yield folder
        folder.chmod(0o755)
        return
    chattr = shutil.which("chattr")
    if chattr is None or subprocess.run([chattr, "+i", folder], check=False).returncode != 0:
        pytest.skip("root, and this filesystem has no immutable attribute: cannot make read-only")
    try:
        yield folder
    finally:
        subprocess.run([chattr, "-i", folder], check=True)


def test_a_read_only_out_is_refused_before_anything_runs(
    tmp_path: Path, read_only_folder: Path
) -> None:
    session = session_copy(tmp_path / "work")
    line = assert_refused(batch(session, "--out", read_only_folder, *CHEAP), "not writable")
    assert str(read_only_folder) in line
    assert sorted(p.name for p in session.parent.iterdir()) == ["session.toml"]  # no store


def _wait_for_lock_holder(out: Path, process: subprocess.Popen) -> None:
    deadline = time.monotonic() + TIMEOUT_S
    lock = out / LOCK_FILE
    while not (lock.exists() and lock.read_text().strip() == str(process.pid)):
        assert process.poll() is None, "the first run ended before taking the folder"
        assert time.monotonic() < deadline, "the first run never took the folder"
        time.sleep(0.02)


def test_a_second_run_into_the_same_out_fails_at_once_and_the_first_finishes(
    tmp_path: Path,
) -> None:
    out = tmp_path / "out"
    first = subprocess.Popen(
        [sys.executable, "-m", "app", "--batch", "quick", "--out", str(out), *CHEAP, "-q"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        _wait_for_lock_holder(out, first)
        first.send_signal(signal.SIGSTOP)  # hold it mid-run, so the two surely overlap
        second = batch("quick", "--out", out, *CHEAP)
        first.send_signal(signal.SIGCONT)
        _, stderr = first.communicate(timeout=TIMEOUT_S)
    finally:
        first.kill()
    assert_refused(second, f"{out}: another batch run (pid {first.pid}) is writing into this")
    assert first.returncode == ExitCode.OK, stderr
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    with open_store(out / "quick.sqlite") as store:
        (only,) = store.list_runs()  # the refused run stored nothing
    assert summary["run_id"] == only.run_id
    again = batch("quick", "--out", out, *CHEAP, "-q")  # one after the other: fine
    assert again.returncode == ExitCode.OK, again.stderr
    assert json.loads((out / "summary.json").read_text(encoding="utf-8"))["run_id"] > only.run_id


def test_a_failing_c_compile_says_it_fell_back_and_leaves_no_scratch(tmp_path: Path) -> None:
    cache = tmp_path / "cache"
    env = {"CC": "/bin/false", "CODESIGN_CACHE_DIR": str(cache), "CODESIGN_NATIVE": "1"}
    done = batch(QUICK, "--out", tmp_path / "out", *CHEAP, env=env)
    assert done.returncode == ExitCode.OK, done.stderr
    notices = [line for line in done.stderr.splitlines() if "fell back" in line]
    assert notices == [
        "codesign: compiling codesign_stages to C failed (/bin/false exited with 1); fell back "
        "to interpreted CasADi functions (same results, slower) (0/1 done)"
    ]
    assert not list(cache.glob(f"{SCRATCH_PREFIX}*")) and not list(cache.glob("*.so"))


def test_a_stdout_pipe_closed_early_still_gets_the_out_files(tmp_path: Path) -> None:
    """`codesign-tui --batch ... | head -1`: the files are written before the tables."""
    process = subprocess.Popen(
        [sys.executable, "-m", "app", "--batch", str(QUICK), "--out", str(tmp_path), *CHEAP],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
    )
    assert process.stdout is not None
    process.stdout.close()  # the reader went away before the first table
    process.wait(timeout=TIMEOUT_S)
    summary = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
    assert summary["status"] == "finished"
