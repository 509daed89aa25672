"""Selection with more catalogue designs than `selection.max_estimated` did not run: it must not
say it found no feasible design (a real co-design of the quick session, 2 tasks x 12 points,
then a selection that refuses to start)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from app.cli import run
from sessions import load_session, save_session, with_overrides
from sessions.runs.batch_outputs import SUMMARY_FILE
from sessions.toml_io import DEFAULTS_DIR

QUICK = DEFAULTS_DIR / "quick.toml"


def _capped_session(folder: Path, max_estimated: int) -> Path:
    spec = with_overrides(load_session(QUICK), tasks=2)
    spec = dataclasses.replace(
        spec, selection=dataclasses.replace(spec.selection, max_estimated=max_estimated)
    )
    path = folder / "capped.toml"
    save_session(spec, path)
    return path


def test_max_estimated_round_trips_through_the_session_file(tmp_path: Path) -> None:
    assert load_session(_capped_session(tmp_path, 7)).selection.max_estimated == 7
    assert "max_estimated = 7" in (tmp_path / "capped.toml").read_text(encoding="utf-8")


def test_too_many_designs_reads_not_run_in_batch_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    session = _capped_session(tmp_path, 1)
    out = tmp_path / "out"
    code = run(["--batch", str(session), "--skip", "compare,simulate,bom", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 0, err
    line = [line for line in err.splitlines() if line.startswith("select: ")][-1]  # its end
    assert line.startswith("select: not run ("), err
    assert "): too many designs: " in line
    assert "catalogue designs, above the limit of 1; none was re-optimised" in line
    assert "raise selection.max_estimated to " in line
    assert "no feasible" not in err and "no_feasible" not in err
    stage = json.loads((out / SUMMARY_FILE).read_text(encoding="utf-8"))["stages"]["select"]
    assert stage["status"] == "not_run"
    assert stage["reason"].split(";")[0].endswith("catalogue designs, above the limit of 1")
    count = int(stage["reason"].split()[3])
    assert count > 1 and f"raise selection.max_estimated to {count} " in stage["reason"]
