"""A real decomposed co-design in `codesign-tui --batch` (the quick session, 6 tasks x 12
points, method decomposed, the co-design alone, in one process: no workers to start) prints
its revised estimate after the outer iteration that makes its pace known (how close it comes is
measured in bench/, not asserted on a 6-task run's timings)."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from app.exit_codes import ExitCode
from codesign.ocp.pace import WARM_ITERATIONS_NEEDED
from sessions.toml_io import DEFAULTS_DIR
from tests.cli.test_stop_signals import batch_command

PACE = re.compile(
    r"^codesign: about (\d+) s left \(pace of outer iterations 1-(\d+): .*; (\d+) s in all\)$"
)
FINISHED = re.compile(r"^codesign: converged in ([\d.]+) s$")
OUTER_ROW = re.compile(r"^codesign:\s+(\d+)\s+\S+e[+-]\d+")


@pytest.mark.numerical
def test_the_batch_prints_the_revised_estimate_once_its_pace_is_known(tmp_path: Path) -> None:
    session = tmp_path / "paced.toml"
    text = (DEFAULTS_DIR / "quick.toml").read_text()
    session.write_text(text.replace('codesign_method = "auto"', 'codesign_method = "decomposed"'))
    args, env = batch_command(
        "--batch", session, "--tasks", "6", "--points", "12",
        "--skip", "compare,select,simulate,bom", "--workers", "1",
    )  # fmt: skip
    done = subprocess.run(args, capture_output=True, text=True, env=env, timeout=120, check=False)
    assert done.returncode == ExitCode.OK, done.stderr
    lines = done.stderr.splitlines()
    paced = [(index, PACE.match(line)) for index, line in enumerate(lines) if PACE.match(line)]
    assert paced, done.stderr
    index, found = paced[0]  # again only when it moved by 2x (timing under load may do that)
    assert found is not None
    assert int(found.group(2)) == WARM_ITERATIONS_NEEDED
    before = OUTER_ROW.match(lines[index - 1])
    assert before is not None and int(before.group(1)) == WARM_ITERATIONS_NEEDED, done.stderr
    assert "rough estimate" in "\n".join(lines[:index]), "the a-priori estimate came first"
    assert any(FINISHED.match(line) for line in lines[index:]), done.stderr
