"""A run stored before the run report (`sessions.runs.report`) had one layout reads as one stored
now: its ranked designs under their old names and its multistart spread with `starts` as a list."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from catalogues import load_catalogue
from codesign.model.design import Design
from codesign.selection.ranking import Candidate, JointParts
from codesign.studies.multistart import MultistartSpread
from sessions import load_session, open_store
from sessions.runs.report import candidate_rows, multistart_rows
from sessions.runs.stored_view import StoredRunView, load_stored_view
from sessions.toml_io import DEFAULTS_DIR, dump_session

NAMES = ("base_yaw", "shoulder_pitch", "elbow_pitch")
SPREAD = MultistartSpread(
    starts=(Design(np.array([0.8, 0.8, 0.8]), np.array([10.0, 10.0, 10.0])),
            Design(np.array([0.3, 0.9, 0.5]), np.array([4.0, 30.0, 70.0]))),
    designs=(Design(np.array([1.0, 1.0, 0.1]), np.array([2.0, 12.0, 50.0])), None),
    costs=(10.5, 12.25),
    usable=(True, False),
    best_start=0,
    screen_points=0,
    refined_cost=None,
)  # fmt: skip
OLD_DESIGN = [
    {"joint": name, "motor_mass_kg": mass, "gear_ratio": ratio}
    for name, mass, ratio in zip(NAMES, (1.0, 1.0, 0.1), (2.0, 12.0, 50.0), strict=True)
]
OLD_CODESIGN: dict[str, Any] = {
    "status": "converged",
    "iterations": 40,
    "total_cost": 31.5,
    "design": OLD_DESIGN,
    "tasks": [],
    "multistart": {
        "best": 0,
        "screen_points": 0,
        "seed": 20261213,
        "best_cost": 10.5,
        "worst_cost": 10.5,
        "worst_over_best": 1.0,
        "relative_spread": 0.0,
        "refined_cost": None,
        "starts": [
            {
                "start": 0,
                "initial_motor_mass_kg": [0.8, 0.8, 0.8],
                "initial_gear_ratio": [10.0, 10.0, 10.0],
                "status": "converged",
                "iterations": 30,
                "total_cost": 10.5,
                "design": OLD_DESIGN,
            },
            {
                "start": 1,
                "initial_motor_mass_kg": [0.3, 0.9, 0.5],
                "initial_gear_ratio": [4.0, 30.0, 70.0],
                "status": "infeasible",
                "iterations": 10,
                "total_cost": 12.25,
                "design": [],
            },
        ],
    },
}
"""A co-design stage summary as the code before the run report stored it."""
OLD_RANKED = {
    "rank": 1,
    "status": "converged",
    "total_cost": 11.0,
    "mean_energy_J": 4.5,
    "mean_duration_s": 0.6,
    "actuator_mass_kg": 2.0,
    "parts": [{"joint": "base_yaw", "motor": "597974", "gearhead": "223080", "ratio": 3.5}],
    "active_constraints": ["base_yaw: torque limit active on 12% of nodes"],
    "limit_violations": [],
    "peak_winding_temperature_C": [25.4],
}
"""A ranked design of a selection stage summary as the code before the run report stored it."""


def stored(tmp_path: Path, codesign: dict[str, Any], ranked: list[dict[str, Any]]) -> StoredRunView:
    """The stored view of a run holding these co-design and selection stage summaries."""
    spec = load_session(DEFAULTS_DIR / "quick.toml")
    tmp_path.mkdir(parents=True, exist_ok=True)
    path = tmp_path / "runs.sqlite"
    with open_store(path) as store:
        run_id = store.start_run(dump_session(spec), spec.name)
        store.finish_stage(run_id, "codesign", "converged", 1.0, 40, codesign)
        select = {"ranked": ranked, "failed": [], "rejections": [], "relax": []}
        store.finish_stage(run_id, "select", "finished", 1.0, 5, select)
        store.finish_run(run_id, "finished")
    view = load_stored_view(path, run_id)
    assert view is not None
    return view


def test_an_old_multistart_record_reads_as_todays_rows(tmp_path: Path) -> None:
    view = stored(tmp_path, OLD_CODESIGN, [])
    assert view.multistart == multistart_rows(SPREAD, NAMES, seed=20261213)


def test_a_new_multistart_record_reads_as_written(tmp_path: Path) -> None:
    rows = multistart_rows(SPREAD, NAMES, seed=5)
    view = stored(tmp_path, {**OLD_CODESIGN, "multistart": rows}, [])
    assert view.multistart == rows
    assert stored(tmp_path / "one", {**OLD_CODESIGN, "multistart": {}}, []).multistart == {}


def test_old_and_new_ranked_rows_read_as_the_same_candidate(tmp_path: Path) -> None:
    (old,) = stored(tmp_path / "old", OLD_CODESIGN, [OLD_RANKED]).candidates
    assert (old.total_cost, old.mean_energy, old.mean_duration) == (11.0, 4.5, 0.6)
    assert old.parts == ("base_yaw: motor 597974 + gearhead 223080, ratio 3.5",)
    assert old.active == ("base_yaw: torque limit active on 12% of nodes",)
    catalogue = load_catalogue()
    motor, gearhead = catalogue.motor("597974"), catalogue.gearheads_in_families(["GP 52 C"])[0]
    candidate = Candidate(rank=2, parts=(JointParts(0, motor, gearhead),), actuators=())
    (row,) = candidate_rows((candidate,), NAMES)
    row.update(cost=11.0, energy_J=4.5, duration_s=0.6)
    (new,) = stored(tmp_path / "new", OLD_CODESIGN, [row]).candidates
    assert (new.rank, new.total_cost, new.mean_energy, new.mean_duration) == (2, 11.0, 4.5, 0.6)
    assert new.mass == pytest.approx(motor.mass + gearhead.mass)
    assert new.parts == (f"base_yaw: motor 597974 + gearhead {gearhead.part_number}, "
                         f"ratio {gearhead.ratio:.4g}",)  # fmt: skip
