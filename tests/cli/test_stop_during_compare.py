"""A first Ctrl-C while the compare stage waits for pool workers inside a solver build ends the
run within 2 s.

The comparison's trajectory optimisations and single-task co-designs run in the pool's
workers; a worker building a one-task fatrop solver (one native call, no callback) sees the
pool's stop only when the build returns (5.6 s after SIGINT here before `app.hard_stop` also
watched the workers). The quick session at 600 points makes each one-task build take seconds;
the solver cache is the test's own and CODESIGN_NATIVE=0 skips the C compile, so the builds are
built, not loaded. The co-design is skipped so that the compare stage starts at once. A
CPU-bound process runs beside it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.cli.stop_harness import assert_stopped_cleanly, interrupt_at
from tests.cli.test_stop_signals import batch_command

SIGNAL_AFTER_S = 0.3
"""After the comparison's trajectory optimisations are handed to the workers."""
TIMEOUT_S = 120.0
WAITING_LINE = "Baseline design + TO, tasks (0/"


@pytest.mark.numerical
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_ctrl_c_while_compare_waits_for_workers_in_a_build_stops_within_2_s(
    tmp_path: Path,
) -> None:
    args, env = batch_command(
        "--batch", "quick", "--out", tmp_path, "--points", "600",
        "--skip", "codesign,select,simulate,bom",
    )  # fmt: skip
    env |= {"CODESIGN_CACHE_DIR": str(tmp_path / "cache"), "CODESIGN_NATIVE": "0"}
    stopped = interrupt_at(args, env, WAITING_LINE, SIGNAL_AFTER_S, TIMEOUT_S)
    assert "compare: finished" not in stopped.stderr, "the comparison ended before the signal"
    assert_stopped_cleanly(stopped, tmp_path / "quick.sqlite")
