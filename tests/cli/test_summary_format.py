"""The keys a real batch run writes into summary.json are the keys `sessions/SUMMARY_FORMAT.md`
documents: none undocumented, and every documented key written (those marked `sometimes`, and
those below an empty list or a null, excepted).

One small run covers every section: the quick session cut to 2 tasks of 8 points, with two
co-design starts and one held-out validation task, through every stage.
"""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path
from typing import Any

import pytest

import sessions
from app.cli import run
from app.exit_codes import ExitCode
from sessions import load_session, save_session
from sessions.runs.batch_outputs import SUMMARY_FILE
from sessions.toml_io import DEFAULTS_DIR

FORMAT = Path(sessions.__file__).parent / "SUMMARY_FORMAT.md"
ROW = re.compile(r"\| `([^`]+)` \| [^|]+ \| ([^|]+) \|")


def documented_keys() -> dict[str, str]:
    """Key path -> its `written` column, from every table of SUMMARY_FORMAT.md."""
    keys = {}
    for line in FORMAT.read_text(encoding="utf-8").splitlines():
        match = ROW.match(line)
        if match:
            keys[match[1]] = match[2].strip()
    return keys


def written_keys(value: Any, documented: set[str], path: str = "") -> tuple[set[str], set[str]]:
    """(every key path in `value`, the paths holding an empty list or a null).

    A key of an object that the documentation writes as `<name>` (data, not a name) takes
    that placeholder; list elements are `[]`.
    """
    keys: set[str] = set()
    empty: set[str] = set()
    if value is None or value == [] or value == {}:
        empty.add(path)
    elif isinstance(value, dict):
        placeholder = next(
            (key for key in documented if re.fullmatch(re.escape(path) + r"\.?<\w+>", key)), None
        )
        for key, item in value.items():
            child = placeholder or (f"{path}.{key}" if path else key)
            keys.add(child)
            more, none = written_keys(item, documented, child)
            keys |= more
            empty |= none
    elif isinstance(value, list) and isinstance(value[0], dict | list):
        for item in value:
            more, none = written_keys(item, documented, f"{path}[]")
            keys |= more
            empty |= none
    return keys, empty


@pytest.fixture(scope="module")
def summary(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    folder = tmp_path_factory.mktemp("summary_format")
    spec = load_session(DEFAULTS_DIR / "quick.toml")
    solver = dataclasses.replace(spec.solver, multistart=2, multistart_points=0)
    session = folder / "two_starts.toml"
    save_session(dataclasses.replace(spec, solver=solver), session)
    out = folder / "out"
    args = ["--batch", str(session), "--tasks", "2", "--points", "8", "--validate-tasks", "1"]
    code = run([*args, "--workers", "1", "--out", str(out), "-q"])
    assert code == ExitCode.OK
    return json.loads((out / SUMMARY_FILE).read_text(encoding="utf-8"))


def test_every_written_key_is_documented(summary: dict[str, Any]) -> None:
    documented = documented_keys()
    written, _ = written_keys(summary, set(documented))
    assert len(documented) > 150, "the tables of SUMMARY_FORMAT.md were not read"
    assert not written - set(documented), "written but not in SUMMARY_FORMAT.md"


def test_every_documented_key_is_written(summary: dict[str, Any]) -> None:
    documented = documented_keys()
    written, empty = written_keys(summary, set(documented))
    assert {"multistart", "validation", "selection", "simulation"} <= written
    missing = {
        key
        for key, when in documented.items()
        if when != "sometimes"
        and key not in written
        and not any(key.startswith(f"{none}.") or key.startswith(f"{none}[]") for none in empty)
    }
    assert not missing, "documented in SUMMARY_FORMAT.md but not written"


@pytest.mark.numerical  # a co-design of 2 tasks at 8 points (about 10 s on 2 cores)
def test_a_selection_with_no_feasible_design_writes_its_reason(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Selection drawing from A-max motors only (the co-design is fitted on the EC flat): no
    pair near the optimum passes at any joint, and summary.json says why, in the batch's line
    and in session terms. The shoulder, out of static reach near the optimum, also gets the
    pairs of an A-max design inside the bounds that holds it screened
    (`holding.holding_design`): what rejects it then is its motion, not gravity."""
    spec = load_session(DEFAULTS_DIR / "quick.toml")
    catalogue = dataclasses.replace(spec.catalogue, selection_families=("A-max",))
    session = tmp_path / "amax.toml"
    save_session(dataclasses.replace(spec, catalogue=catalogue), session)
    out = tmp_path / "out"
    args = ["--batch", str(session), "--tasks", "2", "--points", "8", "--workers", "1"]
    code = run([*args, "--skip", "compare,simulate,bom", "--out", str(out)])
    assert code == ExitCode.OK  # a run that finds no parts is not a failed run
    summary = json.loads((out / SUMMARY_FILE).read_text(encoding="utf-8"))
    select = summary["stages"]["select"]
    assert select["status"] == "no_feasible_design"
    reason = select["reason"]
    relax = summary["selection_checks"]["relax"]
    assert len(relax) == 3 and reason == (
        f"3 joints with no catalogue pair left: {'; '.join(relax)}"
    )
    shoulder = next(line for line in relax if line.startswith("shoulder_pitch: "))
    assert "catalogue pairs rejected" in shoulder and "against gravity" not in shoulder, shoulder
    assert "SelectionSettings." not in reason, "session keys, not engine fields"
    assert "selection.limit_tolerance = " in reason, "the allowance that admits a pair is named"
    printed = [line for line in capsys.readouterr().err.splitlines() if line.startswith("select: ")]
    assert printed[-1].startswith("select: no feasible design (") and printed[-1].endswith(
        f"): {reason}"
    )
    written, _ = written_keys(summary, set(documented_keys()))
    assert "stages.<stage>.reason" in written and not written - set(documented_keys())
