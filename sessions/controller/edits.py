"""Edits of a whole session: another robot, another payload frame, checked settings."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from codesign.errors import CodesignError
from codesign.model.design import Design, DesignBounds
from codesign.model.robot import payload_frame_candidates
from sessions.engine_names import in_session_terms
from sessions.runs.inputs import problem_setup
from sessions.runs.session_catalogue import check_fits_cover, session_fit_floor
from sessions.spec import GeneratedTasks, PerJoint, SessionSpec, TasksSpec

SWAPPED_ROBOT_TASKS = GeneratedTasks(10)
"""The tasks a session gets on a new robot when it generated none (listed ones are dropped)."""


def _one_value(value: PerJoint) -> float:
    """A per-joint value as one value for every joint (the first one given)."""
    return value[0] if isinstance(value, tuple) else value


def swap_robot(spec: SessionSpec, urdf: Path) -> SessionSpec:
    """`spec` adapted to the robot in `urdf`, whose joints may differ in number and names.

    What names or counts the old joints goes: actuator frames and locked joints are cleared,
    per-joint initial design values become one value for every joint (their first), listed tasks
    are dropped and generated ones kept (ten are generated when the session had none). The
    payload frame, masses, weights and every other setting stay.
    """
    robot = dataclasses.replace(
        spec.robot, urdf=str(urdf), urdf_path=urdf, actuator_frames=(), locked_joints=()
    )
    design = dataclasses.replace(
        spec.design,
        initial_motor_mass=_one_value(spec.design.initial_motor_mass),
        initial_gear_ratio=_one_value(spec.design.initial_gear_ratio),
    )
    tasks = TasksSpec(listed=(), generate=spec.tasks.generate or SWAPPED_ROBOT_TASKS)
    return dataclasses.replace(spec, robot=robot, tasks=tasks, design=design)


def payload_frames(spec: SessionSpec, urdf: Path | None = None) -> tuple[str, ...]:
    """The links that can hold the payload, leaf links first, of the session's robot (or of
    `urdf` with the session's locks), in the session's terms.

    Raises:
        CodesignError: The URDF cannot be read (`codesign.model.robot.payload_frame_candidates`).
    """
    robot = spec.robot
    with in_session_terms():
        return payload_frame_candidates(
            urdf or robot.urdf_path,
            locked_joints=robot.locked_joints,
            lock_grippers=robot.lock_grippers,
        )


def with_payload_frame(spec: SessionSpec, frame: str) -> SessionSpec:
    """`spec` with the payload carried by the robot's link `frame`."""
    return dataclasses.replace(spec, robot=dataclasses.replace(spec.robot, payload_frame=frame))


def check_settings(spec: SessionSpec, joint_count: int | None) -> None:
    """Run the engine's own checks on the settings (weights, transcription, design bounds,
    the motor masses the catalogue fits hold at).

    Args:
        spec: The edited session.
        joint_count: nv of the session's robot (None: not loaded; the initial design is then
            not checked against the bounds).

    Raises:
        CodesignError: A setting no solve can use, with the engine's message in the session's
            terms.
    """
    with in_session_terms():
        _check_settings(spec, joint_count)


def _check_settings(spec: SessionSpec, joint_count: int | None) -> None:
    setup = problem_setup(spec)
    setup.weights.validate()
    setup.transcription.validate()
    bounds = DesignBounds(
        motor_mass=tuple(spec.design.motor_mass_bounds),
        gear_ratio=tuple(spec.design.gear_ratio_bounds),
    )
    try:
        floor = session_fit_floor(spec)
    except CodesignError:
        floor = 0.0  # the catalogue's own error is shown where it is loaded
    check_fits_cover(floor, bounds)
    if joint_count is None:
        bounds.validate()
        return
    bounds.validate(
        Design(
            np.array(spec.design.initial_motor_masses(joint_count)),
            np.array(spec.design.initial_gear_ratios(joint_count)),
        )
    )
