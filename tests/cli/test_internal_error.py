"""A bug (an exception none of the user-facing errors) in a batch run: one stderr line with the
exception and the file holding its traceback, exit 1, the run stored as failed.

A bug cannot be had on demand, so these tests put one in: a function of the run raises."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from app import cli_batch
from app.cli import run
from app.exit_codes import ExitCode
from sessions import RunStatus, open_store
from sessions.runs import pipeline
from sessions.runs.pipeline import Stage
from sessions.toml_io import DEFAULTS_DIR

QUICK = DEFAULTS_DIR / "quick.toml"


def _bug(*_arguments: object, **_keywords: object) -> object:
    raise ZeroDivisionError("float division by zero in the bug")


def _one_error_line(stderr: str) -> str:
    lines = stderr.splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("error: internal error: ZeroDivisionError: float division")
    assert "Traceback" not in stderr
    return lines[0]


def test_a_bug_before_any_stage_is_one_line_naming_its_traceback_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("CODESIGN_TUI_CRASH_DIR", str(tmp_path))
    monkeypatch.setattr(cli_batch, "check_session_size", _bug)
    code = run(["--batch", str(QUICK), "--out", str(tmp_path / "out")])
    assert code == ExitCode.INTERNAL == 1
    captured = capsys.readouterr()
    line = _one_error_line(captured.err)
    found = re.search(r"its traceback is in (\S+\.txt);", line)
    assert found, line
    saved = Path(found.group(1))
    assert saved.parent == tmp_path
    text = saved.read_text(encoding="utf-8")
    assert text.startswith("Traceback (most recent call last)")
    assert "in run_batch" in text and "ZeroDivisionError: float division by zero" in text


def test_a_bug_in_a_stage_stores_the_run_as_failed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("CODESIGN_TUI_CRASH_DIR", str(tmp_path))
    monkeypatch.setattr(pipeline, "STAGES", ((Stage.CODESIGN, _bug),))
    out = tmp_path / "out"
    code = run(["--batch", str(QUICK), "--out", str(out), "--quiet"])
    assert code == ExitCode.INTERNAL
    assert "stored as failed" in _one_error_line(capsys.readouterr().err)
    with open_store(out / "quick.sqlite") as store:
        (info,) = store.list_runs()
    assert info.status is RunStatus.FAILED
    assert not (out / "summary.json").exists(), "no summary of a run that crashed"


def test_a_traceback_that_cannot_be_saved_still_gets_its_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("CODESIGN_TUI_CRASH_DIR", str(tmp_path / "no such folder"))
    monkeypatch.setattr(cli_batch, "check_session_size", _bug)
    assert run(["--batch", str(QUICK), "--out", str(tmp_path / "out")]) == ExitCode.INTERNAL
    line = _one_error_line(capsys.readouterr().err)
    assert "its traceback could not be saved (No such file or directory)" in line
