"""The batch run's output folder on a full disk (a file size limit, as ``ulimit -f`` sets one):
refused before the run in one line naming the folder, nothing left behind. The whole run on a
real full file system is `tests/cli/test_full_disk.py`."""

from __future__ import annotations

from pathlib import Path

import pytest

from codesign.errors import CodesignError
from sessions.runs import output_folder
from sessions.runs.output_folder import LOCK_FILE, PROBE_BYTES, claimed_output_folder
from tests.helpers import file_size_limit

FULL_HINT = "free space on its file system, or choose a folder elsewhere with --out"


def test_a_folder_without_room_for_one_block_is_refused_before_the_run(tmp_path: Path) -> None:
    """An empty probe file would still be created on a full disk; `PROBE_BYTES` are not."""
    with pytest.raises(CodesignError) as refused, file_size_limit(PROBE_BYTES // 2):
        with claimed_output_folder(tmp_path):
            pytest.fail("the run must not start")
    assert refused.value.message.startswith(f"{tmp_path}: the output folder is not writable (")
    assert refused.value.hint == FULL_HINT
    assert list(tmp_path.iterdir()) == [], "no probe file, no lock file left"


def test_a_lock_file_that_cannot_take_the_pid_is_one_line_not_a_traceback(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The disk filling between the probe and the lock (was: OSError Errno 28, exit 1)."""
    monkeypatch.setattr(output_folder, "check_writable", lambda folder: None)
    with pytest.raises(CodesignError) as refused, file_size_limit(0):
        with claimed_output_folder(tmp_path):
            pytest.fail("the run must not start")
    assert refused.value.message.startswith(f"{tmp_path / LOCK_FILE}: cannot write the run lock")
    assert refused.value.hint == FULL_HINT


def test_a_folder_with_room_is_claimed_and_keeps_only_its_lock(tmp_path: Path) -> None:
    with claimed_output_folder(tmp_path):
        assert (tmp_path / LOCK_FILE).read_text().strip().isdigit()
    assert [path.name for path in tmp_path.iterdir()] == [LOCK_FILE]
