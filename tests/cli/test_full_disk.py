"""Real `codesign-tui --batch` runs (the quick session) on a full file system: a small tmpfs,
mounted in a private mount namespace (``unshare -rm``) and filled with dd, so nothing outside
the test sees it. Each refusal is one line naming the path, with a documented exit code; the
files and runs that were there before are kept; no temporary file is left.
"""

from __future__ import annotations

import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from app.exit_codes import ExitCode
from sessions.runs.batch_outputs import BOM_FILE, RANKING_FILE, SUMMARY_FILE
from sessions.runs.output_folder import LOCK_FILE
from sessions.toml_io import DEFAULTS_DIR
from tests.cli.test_stop_signals import batch_command

TIMEOUT_S = 300.0
DISK_KB = 1024
OLD_FILES = {SUMMARY_FILE: '{"old": true}\n', RANKING_FILE: "old,ranking\n", BOM_FILE: "old\n"}


def _namespaces_work() -> bool:
    if shutil.which("unshare") is None or not sys.platform.startswith("linux"):
        return False
    probe = "mount -t tmpfs -o size=64k tmpfs /mnt"
    done = subprocess.run(["unshare", "-rm", "sh", "-c", probe], capture_output=True, check=False)
    return done.returncode == 0


pytestmark = pytest.mark.skipif(not _namespaces_work(), reason="needs unshare -rm and tmpfs")


def on_full_disk(
    disk: Path, free_kb: int | None, args: list[str], *, before: str = "", after: str = ""
) -> subprocess.CompletedProcess[str]:
    """Run `codesign-tui args` with a `DISK_KB` tmpfs at `disk` that has `free_kb` left (None:
    none). The shell commands `before` run in the mount before it is filled (copying files in),
    `after` once the run ended, printing what the disk holds after a ``--- after`` line (the
    tmpfs goes with the namespace). The store, if any, is then checked with space freed."""
    fill = (
        f"dd if=/dev/zero of={disk}/fill bs=4k 2>/dev/null"
        if free_kb is None
        else f"dd if=/dev/zero of={disk}/fill bs=1k count=$(( $(df -k {disk} | "
        f"awk 'NR==2 {{print $4}}') - {free_kb} )) 2>/dev/null"
    )
    command, env = batch_command(*args)
    script = (
        f"mount -t tmpfs -o size={DISK_KB}k tmpfs {disk} && {before} {fill}; "
        f'"$@"; code=$?; echo "--- after"; {after or ":"}; rm {disk}/fill; '
        f'[ -f {disk}/q.sqlite ] && "{sys.executable}" -c "{_STORE_CHECK}" {disk}/q.sqlite; '
        "exit $code"
    )
    return subprocess.run(
        ["unshare", "-rm", "sh", "-c", script, "sh", *command],
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        check=False,
    )


_STORE_CHECK = (
    "import sqlite3, sys; db = sqlite3.connect(sys.argv[1]); "
    "print('integrity', db.execute('PRAGMA integrity_check').fetchone()[0]); "
    "print('runs', db.execute('SELECT id, status FROM runs ORDER BY id').fetchall())"
)


def _one_error_line(stderr: str) -> str:
    assert "Traceback" not in stderr, stderr
    errors = [line for line in stderr.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1, stderr
    return errors[0]


def test_a_full_out_is_refused_before_the_run_in_one_line(tmp_path: Path) -> None:
    """0 bytes free (was: OSError Errno 28 from the output-folder lock, a traceback, exit 1)."""
    disk = tmp_path / "disk"
    disk.mkdir()
    session = tmp_path / "q.toml"
    shutil.copy(DEFAULTS_DIR / "quick.toml", session)
    done = on_full_disk(disk, None, ["--batch", session, "--out", disk / "out"])
    assert done.returncode == ExitCode.BAD_INPUT, done.stderr
    line = _one_error_line(done.stderr)
    assert line.startswith(f"error: {disk / 'out'}: the output folder is not writable (No space")
    assert "free space on its file system" in line
    assert not (tmp_path / "q.sqlite").exists(), "refused before the store was opened"


def test_an_out_that_fills_up_keeps_the_old_files_and_the_run_is_stored(tmp_path: Path) -> None:
    """Room for the probe and the lock, not for summary.json (28 kB): the previous run's files
    stay whole and together, the one line names the file and the run kept in the store."""
    disk = tmp_path / "disk"
    seed = tmp_path / "old"
    for folder in (disk, seed):
        folder.mkdir()
    for name, text in OLD_FILES.items():
        (seed / name).write_text(text, encoding="utf-8")
    session = tmp_path / "q.toml"
    shutil.copy(DEFAULTS_DIR / "quick.toml", session)
    copy = f"mkdir {disk}/out && cp {seed}/* {disk}/out/ &&"
    show = f"LC_ALL=C ls -A {disk}/out; cat {' '.join(f'{disk}/out/{name}' for name in OLD_FILES)}"
    args = ["--batch", session, "--out", disk / "out", "-q"]
    done = on_full_disk(disk, 12, args, before=copy, after=show)
    assert done.returncode == ExitCode.BAD_INPUT, done.stderr
    line = _one_error_line(done.stderr)
    store = tmp_path / "q.sqlite"
    assert line.startswith(f"error: {disk / 'out' / SUMMARY_FILE}: cannot write (No space left")
    assert f"run 1 (finished) is kept in {store}" in line
    after = done.stdout.split("--- after\n", 1)[1]
    names = sorted([LOCK_FILE, *OLD_FILES])
    assert after.split("\n")[: len(names)] == names, "the old files, no temporary file"
    assert after.split("\n", len(names))[-1] == "".join(OLD_FILES.values()), "whole, unchanged"
    with sqlite3.connect(store) as db:
        assert db.execute("SELECT status FROM runs").fetchall() == [("finished",)]


def test_a_store_that_fills_up_mid_run_keeps_the_runs_before_it(tmp_path: Path) -> None:
    """The session and its store on the small disk, with one run stored on a roomy disk first:
    the second run fails at a store write with exit 4 and one line naming the store; the
    first run is still there and the store passes PRAGMA integrity_check once space is freed."""
    session = tmp_path / "q.toml"
    shutil.copy(DEFAULTS_DIR / "quick.toml", session)
    # the first run only has to leave a finished run in the store: one task, co-design only
    quick = ("--tasks", "1", "--skip", "compare,select,simulate,bom")
    command, env = batch_command("--batch", session, "-q", *quick)
    first = subprocess.run(command, env=env, capture_output=True, text=True, timeout=TIMEOUT_S)
    assert first.returncode == ExitCode.OK, first.stderr
    disk = tmp_path / "disk"
    disk.mkdir()
    copy = f"cp {session} {tmp_path / 'q.sqlite'} {disk}/ &&"
    done = on_full_disk(disk, 64, ["--batch", disk / "q.toml", "-q"], before=copy)
    assert done.returncode == ExitCode.STORE, done.stderr
    line = _one_error_line(done.stderr)
    assert line.startswith(f"error: {disk / 'q.sqlite'}: result store error: "), line
    assert "kB free: free some space; the runs stored before are kept" in line
    report = done.stdout.split("--- after", 1)[1]
    assert "integrity ok" in report
    runs = report.split("runs ", 1)[1].strip()
    assert runs.startswith("[(1, 'finished'), (2, "), runs
