"""Selection's re-optimisation imposes the gearhead ratings, so a ranked candidate keeps them.

A real co-design (arm3, 2 tasks, N_p 12) is selected against a catalogue whose GP 42 C 203123
(the shoulder's gearhead) is rated below what the co-design asks of it. Before the ratings were
NLP constraints such a pair ranked with a `limit_violations` entry; now its re-optimised motion
keeps every rating, and a motion that breaks one cannot rank.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from catalogues.fits import fit_motors, nominal_gearhead_mass
from catalogues.friction import FrictionModel, fit_friction
from catalogues.records import Catalogue
from codesign.model.actuation import discrete_actuator
from codesign.model.design import Design, ParametricActuation
from codesign.model.ratings import DriveRatings
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec, random_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult
from codesign.ocp.transcription import Transcription
from codesign.selection.loads import trajectory_loads
from codesign.selection.ranking import SelectionSettings, _rank, select_components
from codesign.selection.reoptimise import SolveContext, reoptimise
from codesign.solvers.solve import ProblemSetup, optimise_trajectories, solve_problem
from tests.helpers import fixed_design_problem

SETUP = ProblemSetup(transcription=Transcription(points=12))
SHOULDER = 1
GEARHEAD = "203123"


@pytest.fixture(scope="module")
def friction(catalogue: Catalogue) -> FrictionModel:
    # conservative: its co-design puts the shoulder on GP 42 C 203123, the gearhead weakened here
    return fit_friction(catalogue, kind="conservative")


@pytest.fixture(scope="module")
def codesign(
    arm3: RobotModel, catalogue: Catalogue, friction: FrictionModel
) -> tuple[tuple[TaskSpec, ...], SolveResult]:
    actuation = ParametricActuation(
        fit_motors(catalogue), friction, nominal_gearhead_mass(catalogue)
    )
    tasks = tuple(random_tasks(arm3, 2, seed=1))
    result = solve_problem(
        CodesignProblem(arm3, tuple(tasks), actuation, Design.uniform(3, 0.8, 15), setup=SETUP)
    )
    assert result.status.usable and result.design is not None
    return tasks, result


def _codesign_peak(arm3: RobotModel, result: SolveResult, ratio: float) -> float:
    """Peak shoulder joint torque of the co-design's motion (it is the same at any ratio)."""
    assert result.design is not None
    loads = trajectory_loads(result.tasks, list(result.design.gear_ratio), arm3.joint_names)
    return loads[SHOULDER].peak_torque


def _peak_joint_torque(result: SolveResult, ratio: float) -> float:
    return max(float(np.max(np.abs(ratio * t.tau_m[:, SHOULDER]))) for t in result.tasks)


def test_lowered_torque_rating_is_kept_by_every_ranked_candidate(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    codesign: tuple[tuple[TaskSpec, ...], SolveResult],
) -> None:
    tasks, result = codesign
    original = catalogue.gearhead(GEARHEAD)
    rating = 0.85 * _codesign_peak(arm3, result, original.ratio)
    weak = dataclasses.replace(original, intermittent_torque=rating)
    weakened = dataclasses.replace(
        catalogue,
        gearheads=tuple(weak if g.part_number == GEARHEAD else g for g in catalogue.gearheads),
    )
    # 25 % allowance: the pre-solve screen lets the pair through on the co-design's motion.
    # estimate_error 1: every design is re-optimised, so those with the weak gearhead are too.
    settings = SelectionSettings(neighbours=1, workers=1, limit_tolerance=0.25, estimate_error=1.0)
    selection = select_components(
        fixed_design_problem(arm3, tasks, SETUP), result, weakened, friction, settings=settings
    )
    using = [c for c in selection.candidates if c.parts[SHOULDER].gearhead.part_number == GEARHEAD]
    assert using, "the weakened gearhead must reach the ranking for this test to mean anything"
    for candidate in using:
        assert candidate.result is not None and not candidate.limit_violations
        peak = _peak_joint_torque(candidate.result, weak.ratio)
        assert peak <= rating * (1.0 + 1e-6)
        assert any("max intermittent torque" in r for r in candidate.reoptimised_under_ratings)
    # The result names the pair, the limit, and what fitting it cost in its best design.
    rated = [p for p in selection.reoptimised_under_ratings if p.gearhead_part == GEARHEAD]
    assert rated and all(p.joint == SHOULDER for p in rated)
    best = min(rated, key=lambda p: p.best_rank or len(selection.candidates) + 1)
    assert best.best_rank == min(c.rank for c in using if c.rank is not None)
    assert math.isfinite(best.energy_change) and math.isfinite(best.duration_change)
    assert "re-optimised under its ratings (rank " in best.describe()
    unaffected = [c for c in selection.candidates if c not in using]
    assert all(
        not c.reoptimised_under_ratings
        or all(GEARHEAD not in r for r in c.reoptimised_under_ratings)
        for c in unaffected
    )

    # The same design re-optimised without the ratings (as before) breaks the rating, and
    # such a motion is no longer ranked: it lands among the failed candidates with the reason.
    design = next(
        tuple(
            (parts, discrete_actuator(parts.motor, parts.gearhead, friction))
            for parts in candidate.parts
        )
        for candidate in using
    )
    context = SolveContext(arm3, tasks, SETUP, result)
    unrated = reoptimise(context, tuple(actuator for _, actuator in design))
    assert _peak_joint_torque(unrated, weak.ratio) > rating * 1.01
    ranked, failed = _rank([design], [unrated], arm3.joint_names)
    assert ranked == ()
    (candidate,) = failed
    assert any("max intermittent torque" in v for v in candidate.limit_violations)


def test_continuous_torque_and_input_speed_ratings_are_constraints(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    codesign: tuple[tuple[TaskSpec, ...], SolveResult],
) -> None:
    tasks, _ = codesign
    motor, gearhead = catalogue.motor("339287"), catalogue.gearhead(GEARHEAD)
    actuators = [discrete_actuator(motor, gearhead, friction)] * 3
    free = optimise_trajectories(fixed_design_problem(arm3, tasks, SETUP), actuators)
    ratio = gearhead.ratio
    loads = trajectory_loads(free.tasks, [ratio] * 3, arm3.joint_names)[SHOULDER]
    rms_limit, speed_limit = 0.8 * loads.rms_torque, 0.8 * ratio * loads.peak_speed
    unlimited = DriveRatings(np.inf, np.inf, np.inf)
    rated = DriveRatings(np.inf, rms_limit, speed_limit)
    ratings = [unlimited, rated, unlimited]
    bound = optimise_trajectories(
        fixed_design_problem(arm3, tasks, SETUP), actuators, ratings=ratings
    )
    assert bound.status.usable
    after = trajectory_loads(bound.tasks, [ratio] * 3, arm3.joint_names)[SHOULDER]
    assert after.rms_torque <= rms_limit * (1.0 + 1e-6)
    assert ratio * after.peak_speed <= speed_limit * (1.0 + 1e-6)
    assert bound.total_cost > free.total_cost  # the ratings bind: the motion had to change
