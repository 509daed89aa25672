"""Ctrl-C during the fatrop solver build of a real `codesign-tui --batch` run ends it at once.

The build is one CasADi call that looks at no cancel (10 s idle for arm3 at 60 tasks x 30
points, measured); `app.hard_stop` ends the run from a thread instead. The solver cache is the
test's own (CODESIGN_CACHE_DIR), so the shape is built, not loaded; CODESIGN_NATIVE=0 skips the
C compile so that the phase seen is the build. A CPU-bound process runs beside it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sessions.toml_io import DEFAULTS_DIR
from tests.cli.stop_harness import assert_stopped_cleanly, interrupt_at
from tests.cli.test_stop_signals import batch_command

SIGNAL_AFTER_S = 2.0
"""Into the build: well inside it (10 s idle), and past the build's first Python steps."""
TIMEOUT_S = 180.0


@pytest.mark.numerical
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_ctrl_c_during_the_solver_build_stops_the_batch_run_within_2_s(tmp_path: Path) -> None:
    session = tmp_path / "build.toml"
    text = (DEFAULTS_DIR / "quick.toml").read_text()
    session.write_text(text.replace('codesign_method = "auto"', 'codesign_method = "monolithic"'))
    args, env = batch_command(
        "--batch", session, "--out", tmp_path / "out", "--tasks", "60", "--points", "30",
        "--skip", "compare,select,simulate",
    )  # fmt: skip
    env |= {"CODESIGN_CACHE_DIR": str(tmp_path / "cache"), "CODESIGN_NATIVE": "0"}
    stopped = interrupt_at(
        args, env, "building or loading the fatrop solver", SIGNAL_AFTER_S, TIMEOUT_S
    )
    assert "solving" not in stopped.stderr, "the build ended before the signal: make it larger"
    assert_stopped_cleanly(stopped, tmp_path / "build.sqlite")
