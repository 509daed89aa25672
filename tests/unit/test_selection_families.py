"""Selection across maxon's lines: unpairable motors left out with reasons, neighbours by line."""

from __future__ import annotations

import numpy as np
import pytest

from catalogues.families import is_configurable, line_of
from catalogues.fits import fit_motors, nominal_gearhead_mass
from catalogues.friction import PAPER_PAIRINGS, FrictionModel, fit_friction
from catalogues.records import Catalogue
from codesign.errors import SelectionError
from codesign.model.design import Design, ParametricActuation
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec, random_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult
from codesign.ocp.transcription import Transcription
from codesign.selection.loads import JointLoads
from codesign.selection.pairable import split_pairable, unpairable_rejections
from codesign.selection.ranking import SelectionSettings, select_components
from codesign.solvers.solve import ProblemSetup, solve_problem
from tests.helpers import fixed_design_problem

SETUP = ProblemSetup(transcription=Transcription(points=12))


@pytest.fixture(scope="module")
def friction(catalogue: Catalogue) -> FrictionModel:
    return fit_friction(catalogue)


def test_configurable_and_unlisted_motors_are_not_pairable(catalogue: Catalogue) -> None:
    motors = catalogue.filter_motors(["brushless"], selectable_only=True)
    pairable, unpairable = split_pairable(catalogue, motors, PAPER_PAIRINGS)
    assert len(pairable) + len(unpairable) == len(motors)
    assert not any(is_configurable(m.family) for m in pairable)
    fixed = {m.part_number for m in unpairable if not is_configurable(m.family)}
    assert fixed == {"236679", "411812"}  # EC 14 flat; an EC 45 flat row from a third party
    assert "500267" in {m.part_number for m in pairable}  # EC 90 flat via the paper's GP 52 C
    lines = {line_of(m.family).name for m in pairable}  # type: ignore[union-attr]
    assert lines == {"EC flat", "EC", "EC-4pole", "EC-i", "EC-max"}
    _, without_paper = split_pairable(catalogue, motors, {})
    assert "500267" in {m.part_number for m in without_paper}


def test_unpairable_neighbours_are_rejected_once_per_family_and_mass(catalogue: Catalogue) -> None:
    motors = catalogue.filter_motors(["brushless"], selectable_only=True)
    _, unpairable = split_pairable(catalogue, motors, PAPER_PAIRINGS)
    loads = JointLoads.from_arrays(0, "base_yaw", [np.full(5, 0.5)], [np.zeros(5)], ["t"])
    rejections = unpairable_rejections(loads, 0.1, motors, unpairable, 1)
    assert rejections, "ECX SPEED 19 L (0.100 kg) is a neighbour of 0.1 kg"
    ecx = [r for r in rejections if "ECX SPEED 19 L" in r.reason]
    assert len(ecx) == 1
    assert "29 more of its family" in ecx[0].reason and "GPX" in ecx[0].reason
    assert ecx[0].reason.startswith("base_yaw: ") and ecx[0].gearhead_part == ""


@pytest.fixture(scope="module")
def tiny(
    arm3: RobotModel, catalogue: Catalogue, friction: FrictionModel
) -> tuple[tuple[TaskSpec, ...], SolveResult]:
    """A real co-design on the default (EC flat) model: arm3, 2 tasks (seed 1), N_p 12."""
    actuation = ParametricActuation(
        fit_motors(catalogue), friction, nominal_gearhead_mass(catalogue)
    )
    tasks = random_tasks(arm3, 2, seed=1)
    result = solve_problem(
        CodesignProblem(arm3, tuple(tasks), actuation, Design.uniform(3, 0.8, 15), setup=SETUP)
    )
    assert result.status.usable
    return tasks, result


def test_selection_draws_neighbours_across_lines(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    tiny: tuple[tuple[TaskSpec, ...], SolveResult],
) -> None:
    tasks, codesign = tiny
    settings = SelectionSettings(neighbours=1, workers=1, motor_families=("brushless",))
    result = select_components(
        fixed_design_problem(arm3, tasks, SETUP), codesign, catalogue, friction, settings=settings
    )
    offered = {parts.motor.family for joint in result.options_per_joint for parts in joint}
    tried = offered | {catalogue.motor(r.motor_part).family for r in result.rejections}
    lines = {line_of(family).name for family in tried}  # type: ignore[union-attr]
    assert {"EC flat", "EC-max", "ECX SPEED"} <= lines, tried
    assert not any(is_configurable(family) for family in offered)
    assert result.winner is not None
    for joint, parts in zip(result.options_per_joint, result.winner.parts, strict=True):
        gearheads = catalogue.gearheads_for(parts.motor.part_number) or (
            catalogue.gearheads_in_families(PAPER_PAIRINGS.get(parts.motor.family, ()))
        )
        assert parts.gearhead in gearheads  # every pair is maxon's (or the paper's)
        masses = sorted({p.motor.mass for p in joint})
        design_mass = float(codesign.design.motor_mass[parts.joint])  # type: ignore[union-attr]
        assert masses[0] <= design_mass or masses[-1] > design_mass
    # the ECX SPEED motors next to the optimum are named, with the reason
    assert any("GPX" in r.reason for r in result.rejections)


def test_selecting_only_configurable_motors_is_refused_with_the_reason(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    tiny: tuple[tuple[TaskSpec, ...], SolveResult],
) -> None:
    tasks, codesign = tiny
    settings = SelectionSettings(workers=1, motor_families=("DCX",))
    with pytest.raises(SelectionError, match="configurable line") as caught:
        select_components(
            fixed_design_problem(arm3, tasks, SETUP),
            codesign,
            catalogue,
            friction,
            settings=settings,
        )
    assert "GPX" in caught.value.message and "brushless GP" in caught.value.hint
