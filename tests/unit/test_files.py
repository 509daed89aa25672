"""The one atomic text writer: whole files, kept permissions, nothing left behind, fsyncs."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from codesign.files import (
    NEW_FILE_MODE,
    FileRefused,
    read_text_bounded,
    write_text_atomically,
    write_texts_atomically,
)
from tests.helpers import file_size_limit


def test_writes_the_text_verbatim_with_new_file_permissions(tmp_path: Path) -> None:
    path = tmp_path / "summary.json"
    text = '{\n  "energy_J": 5.6,\r\n  "name": "bras à 3 axes"\n}\n'
    assert write_text_atomically(path, text) == path
    assert path.read_bytes() == text.encode("utf-8")
    assert stat.S_IMODE(path.stat().st_mode) == NEW_FILE_MODE


def test_replacing_a_file_keeps_its_permissions(tmp_path: Path) -> None:
    path = tmp_path / "session.toml"
    path.write_text("old\n", encoding="utf-8")
    path.chmod(0o600)
    write_text_atomically(path, "new\n")
    assert path.read_text(encoding="utf-8") == "new\n"
    assert stat.S_IMODE(path.stat().st_mode) == 0o600


def test_a_failed_write_keeps_the_old_target_and_leaves_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "bom.csv"
    target.mkdir()  # a rename over a folder fails after the temporary file is written
    (target / "inside.txt").write_text("kept", encoding="utf-8")
    with pytest.raises(OSError):
        write_text_atomically(target, "a,b\n")
    assert (target / "inside.txt").read_text(encoding="utf-8") == "kept"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bom.csv"]


def test_file_and_folder_are_both_synced(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    synced: list[bool] = []
    real_fsync = os.fsync

    def recording_fsync(descriptor: int) -> None:
        synced.append(stat.S_ISDIR(os.fstat(descriptor).st_mode))
        real_fsync(descriptor)

    monkeypatch.setattr(os, "fsync", recording_fsync)
    write_text_atomically(tmp_path / "ranking.csv", "rank\n1\n")
    assert synced == [False, True]  # the file's data first, then the folder's rename


def test_a_bounded_read_refuses_devices_fifos_folders_and_big_files(tmp_path: Path) -> None:
    fifo = tmp_path / "session.toml"
    os.mkfifo(fifo)  # opening it would wait for a writer for ever
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * 101)
    for path, reason in (
        (Path("/dev/zero"), "a character device"),
        (fifo, "a FIFO"),
        (tmp_path, "a folder"),
        (big, "larger than the 0.0001 MB limit"),
    ):
        with pytest.raises(FileRefused, match=reason):
            read_text_bounded(path, 100)


def test_a_bounded_read_returns_the_text_without_a_byte_order_mark(tmp_path: Path) -> None:
    path = tmp_path / "session.toml"
    path.write_bytes(b"\xef\xbb\xbfname = 'bras \xc3\xa0 3 axes'\n")
    assert read_text_bounded(path, 100) == "name = 'bras à 3 axes'\n"
    with pytest.raises(FileNotFoundError):
        read_text_bounded(tmp_path / "missing.toml", 100)


def test_a_set_of_files_is_replaced_together_or_not_at_all(tmp_path: Path) -> None:
    """A full disk (here a 1 kB file size limit) at the second file leaves both old files as
    they were (not a new summary beside an old ranking) and no temporary file; the error names
    the file that did not fit."""
    small, big = tmp_path / "summary.json", tmp_path / "ranking.csv"
    small.write_text("old summary\n", encoding="utf-8")
    big.write_text("old ranking\n", encoding="utf-8")
    with pytest.raises(OSError) as failed, file_size_limit(1024):
        write_texts_atomically({small: "new summary\n", big: "x" * 4096})
    assert failed.value.filename == str(big)
    assert small.read_text(encoding="utf-8") == "old summary\n"
    assert big.read_text(encoding="utf-8") == "old ranking\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ranking.csv", "summary.json"]
    assert write_texts_atomically({small: "new\n", big: "new,\n"}) == (small, big)
    assert (small.read_text(encoding="utf-8"), big.read_text(encoding="utf-8")) == (
        "new\n",
        "new,\n",
    )
