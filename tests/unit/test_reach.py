"""Robots the catalogue cannot drive: gravity at the tasks against the strongest catalogue pair."""

from __future__ import annotations

import itertools
import math
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from catalogues.friction import PAPER_PAIRINGS
from catalogues.records import Catalogue
from codesign.errors import OutOfReachError
from codesign.selection.holding import holding_needs, tried_pairs
from codesign.selection.reach import strongest_pair
from codesign.selection.static_load import gravity_needs, pair_static_torque
from sessions.runs.inputs import problem_inputs, selection_settings
from sessions.runs.reach_check import refuse_out_of_reach, session_reach
from sessions.toml_io import default_session, load_session
from tests.helpers import example_robot_data_dir

ROOT = Path(__file__).resolve().parents[2]


def ur5_session(folder: Path, *, tasks: int = 3, extra: str = "") -> Path:
    """A session of the UR5 of example-robot-data with the default catalogue."""
    root = example_robot_data_dir()
    assert root is not None, "example-robot-data (a test dependency) is not installed"
    path = folder / "ur5.toml"
    path.write_text(
        f"""schema_version = 1
name = "ur5"
[robot]
urdf = "{root / "ur_description/urdf/ur5_robot.urdf"}"
payload_frame = "tool0"
[tasks]
generate = {{ count = {tasks}, seed = 7 }}
{extra}""",
        encoding="utf-8",
    )
    return path


def low_ratio_arm3(folder: Path, *, payload_mass: float = 5.0) -> Path:
    """The quick arm3 session with its gear ratios bounded to 6 and a heavy payload: the families'
    strongest pair (45 N·m at 42.88:1) holds the shoulder, but no pair selection tries inside the
    bounds does (the GP 52 C up to 12.25:1, two ratios past the bound, holds 22.5 N·m)."""
    text = (ROOT / "sessions/defaults/quick.toml").read_text(encoding="utf-8")
    for key, value in (
        ("name", '"arm3-low-ratio"'),
        ("payload_mass", f"{payload_mass}"),
        ("initial_gear_ratio", "4.0"),
        ("gear_ratio_bounds", "[1.0, 6.0]"),
    ):
        text = re.sub(rf"(?m)^{key} = .*$", f"{key} = {value}", text)
    path = folder / "low_ratio.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_the_strongest_pair_is_a_catalogue_row(catalogue: Catalogue) -> None:
    motors = catalogue.filter_motors(selectable_only=True)
    pair = strongest_pair(catalogue, motors, PAPER_PAIRINGS)
    assert pair is not None
    # GP 52 C 223089: 45 N m max intermittent output torque in maxon_gp_gearheads.csv
    assert pair.gearhead.part_number == "223089" and pair.limited_by == "gearhead rating"
    assert pair.torque == pytest.approx(pair.gearhead.intermittent_torque, rel=1e-12) == 45.0
    torque, limit = pair_static_torque(pair.motor, pair.gearhead)
    motor = pair.motor
    by_motor = pair.gearhead.ratio * min(
        3 * motor.nominal_torque,
        motor.motor_constant * math.sqrt(motor.nominal_power),
        motor.stall_torque,
    )
    assert torque == min(by_motor, pair.gearhead.intermittent_torque) and limit
    every = [
        pair_static_torque(m, g)[0] for m in motors for g in catalogue.gearheads_for(m.part_number)
    ]
    assert max(every) <= pair.torque


def test_ur5_shoulder_is_out_of_reach_by_gravity(tmp_path: Path) -> None:
    inputs = problem_inputs(load_session(ur5_session(tmp_path)))
    reach = session_reach(inputs)
    names = [j.joint_name for j in reach.out_of_reach]
    assert names == ["shoulder_lift_joint"]
    shoulder = reach.out_of_reach[0]
    # independent: pin.rnea at rest with the same point masses, at the configuration named
    masses = np.array([j.mass for j in reach.joints])
    model = inputs.robot.model_with_masses(masses, inputs.setup.payload_mass)
    data = model.createData()
    task_index, which = shoulder.need_at.split()[1], shoulder.need_at.split()[2]
    task = inputs.tasks[int(task_index) - 1]
    q = task.start if which == "start" else task.end_guess
    tau = pin.rnea(model, data, q, np.zeros(6), np.zeros(6))
    assert shoulder.need == pytest.approx(abs(tau[1]), rel=1e-9)
    assert shoulder.need > 60.0 and shoulder.strongest == 45.0
    assert shoulder.need_without_payload < shoulder.need
    message, hint = reach.message(), reach.hint()
    short = f"{shoulder.need / 45.0:.2g}x short"  # 71.4 N·m: the wrist's parts hold its joints
    assert "shoulder_lift_joint needs" in message and short in message
    assert "GP 52 C" in message and "holds 45 N·m, limited by its gearhead rating" in message
    assert "no family of the catalogue reaches" in hint and "catalogue.extra_files" in hint
    assert "with no payload" in hint


def test_an_out_of_reach_robot_is_refused_only_when_selecting(tmp_path: Path) -> None:
    inputs = problem_inputs(load_session(ur5_session(tmp_path)))
    with pytest.raises(OutOfReachError, match="out of reach of the catalogue"):
        refuse_out_of_reach(inputs, selecting=True)
    warnings = refuse_out_of_reach(inputs, selecting=False)
    assert any("the selection is skipped, so the co-design runs" in w for w in warnings)


def test_the_paper_arm_is_in_reach() -> None:
    inputs = problem_inputs(default_session("quick"))
    reach = session_reach(inputs)
    assert reach.ok and reach.message() == "" and reach.wall_time < 5.0
    assert all(0.0 <= j.need < j.strongest for j in reach.joints)


def test_a_baseline_peak_above_the_strongest_pair_is_a_warning() -> None:
    """The baseline's trapezoid is the second need: its peak against the strongest pair."""
    import dataclasses

    from codesign.solvers.solve import evaluate_baseline
    from sessions.runs.reach_check import baseline_peak_warnings

    inputs = problem_inputs(default_session("quick"))
    reach = session_reach(inputs)
    assert reach.ok and reach.strongest is not None
    assert baseline_peak_warnings(inputs, reach) == ()  # the paper arm's baseline fits
    problem = inputs.problem
    baseline = evaluate_baseline(
        problem, actuators=problem.actuation.for_design(problem.initial_design)
    )
    # independent: joint torque = n tau_m at every node of every task
    ratios = np.array([float(a.gear_ratio) for a in baseline.actuators])
    peaks = np.max([np.max(np.abs(t.tau_m * ratios), axis=0) for t in baseline.tasks], axis=0)
    weak = dataclasses.replace(reach.strongest, torque=float(peaks[1]) * 0.9)
    warnings = baseline_peak_warnings(inputs, dataclasses.replace(reach, strongest=weak))
    names = [w.split(": ")[1] for w in warnings]
    assert "shoulder_pitch" in names
    assert all("trajectory optimisation must slow it down" in w for w in warnings)
    assert len(warnings) == int(np.sum(peaks > weak.torque))


def test_a_robot_selection_must_refuse_for_its_static_load_is_refused_first(
    tmp_path: Path,
) -> None:
    """The check before the co-design and selection's static-load check are one computation.

    Before, the check took the families' strongest pair at any ratio and the lightest motor
    bound plus the nominal gearhead at every joint: it passed this session, a co-design ran
    (17 s, infeasible at the bounds) and selection had no pair inside the bounds that holds the
    shoulder."""
    inputs = problem_inputs(load_session(low_ratio_arm3(tmp_path)))
    reach = session_reach(inputs)
    assert [j.joint_name for j in reach.out_of_reach] == ["shoulder_pitch"]
    shoulder = reach.out_of_reach[0]
    assert reach.strongest is not None and reach.strongest.torque == 22.5  # GP 52 C, 2 stages
    assert reach.strongest.gearhead.ratio <= 12.25 < reach.unbounded.gearhead.ratio
    robot, tasks, payload = inputs.robot, inputs.tasks, inputs.setup.payload_mass
    old_mass = inputs.bounds.motor_mass[0] + inputs.actuation.gearhead_mass
    old_need, _ = gravity_needs(robot, tasks, [old_mass] * robot.nv, payload)
    assert old_need[1] < reach.unbounded.torque == 45.0, "the old check passed"
    assert shoulder.need > reach.strongest.torque
    # selection's check at optima across the bounds, the same computation on the pairs it tries
    # there: it refuses the shoulder (needing at least as much) or, where no pair tried holds
    # the elbow, the elbow
    settings = selection_settings(inputs.spec, workers=1)
    motors = inputs.catalogue.filter_motors(
        settings.motor_families, settings.voltages, bare_only=True, selectable_only=True
    )
    for target in itertools.product((0.1, 0.5, 1.0), (1.0, 3.5, 6.0)):
        tried = tried_pairs(
            target, motors, inputs.catalogue, count=settings.neighbours,
            pairings=settings.extra_pairings,
        )  # fmt: skip
        needs = holding_needs(robot, tasks, [tried] * robot.nv, payload)
        refused = needs.out_of_reach()
        assert refused in ((1,), (2,), (1, 2)), target
        if 2 not in refused:
            assert needs.torque[1] >= shoulder.need * (1 - 1e-12)
            assert not any(pair.holds(needs.torque[1]) for pair in tried), target
    message, hint = reach.message(), reach.hint()
    assert message.startswith("arm3: 1 joint out of reach of the catalogue: shoulder_pitch needs")
    assert "selection may pick inside the design bounds" in message and "22.5 N·m" in message
    assert hint.startswith("widen DesignBounds.gear_ratio") and "42.88:1" in hint
