"""A process reads the same catalogue files once; a file changed since is read again."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from catalogues import load_catalogue
from catalogues.errors import CatalogueError

USER_MOTORS = Path(__file__).parents[1] / "data" / "catalogues" / "user_motors.csv"


def test_the_same_files_give_the_same_catalogue_without_reading_them_again() -> None:
    assert load_catalogue() is load_catalogue()


def test_an_edited_extra_file_is_read_again(tmp_path: Path) -> None:
    extra = tmp_path / "motors.csv"
    shutil.copy(USER_MOTORS, extra)
    before = load_catalogue(extra_files=[extra])
    assert before.motor("TEST-M1").mass == 0.5
    extra.write_text(extra.read_text().replace(",500,2000,", ",700,2000,"))
    stat = extra.stat()  # same-second edits: move the mtime on so only the content can differ
    os.utime(extra, ns=(stat.st_atime_ns, stat.st_mtime_ns + 1_000_000_000))
    after = load_catalogue(extra_files=[extra])
    assert after.motor("TEST-M1").mass == 0.7
    assert load_catalogue() is not after  # the bundled files alone are another load


def test_a_missing_file_still_fails_every_time(tmp_path: Path) -> None:
    missing = tmp_path / "gone.csv"
    for _ in range(2):
        with pytest.raises(CatalogueError, match=r"gone\.csv"):
            load_catalogue(extra_files=[missing])
