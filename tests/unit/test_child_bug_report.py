"""A bug in the solver process (the app's runs and studies run there) reaches the caller as one
error whose hint names the file holding the child's traceback (a real spawned child)."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import pytest

from codesign.errors import EnvironmentProblem
from sessions.runs.child import run_in_child


def buggy_work(*, send: Callable[[object], None], cancel: Callable[[], bool]) -> None:
    """A work function with a bug in it."""
    raise KeyError("a key the code forgot")


def test_a_bug_in_the_child_names_the_file_with_its_traceback(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("CODESIGN_TUI_CRASH_DIR", str(tmp_path))  # the spawned child inherits it
    with pytest.raises(EnvironmentProblem) as raised:
        run_in_child(buggy_work, (), relay=lambda item: None, cancel=lambda: False)
    error = raised.value
    assert error.message == "KeyError: 'a key the code forgot'"
    found = re.search(r"its traceback is in (\S+\.txt); please report it", error.hint or "")
    assert found, error.hint
    saved = Path(found.group(1))
    assert saved.parent == tmp_path
    text = saved.read_text(encoding="utf-8")
    assert "in buggy_work" in text and text.rstrip().endswith("KeyError: 'a key the code forgot'")
