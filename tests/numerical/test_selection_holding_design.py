"""Selection does not give up on a joint the catalogue can hold: when no pair near the
co-design's optimum holds a joint's static load, the pairs of a catalogue design inside the
design bounds that holds every joint (`holding.holding_design`) are screened too (the xArm7's
joint2: 48 N·m needed with the parts rounded up near the optimum, 45 held there, while a design
with lighter parts beyond it holds)."""

from __future__ import annotations

import dataclasses

import pytest

from codesign import select_components, solve_problem
from codesign.model.design import Design
from codesign.selection.holding import reachable_pairs
from sessions import default_session
from sessions.runs.inputs import problem_inputs, selection_settings

pytestmark = pytest.mark.numerical


def test_a_joint_out_of_static_reach_near_the_optimum_gets_a_holding_pair_screened() -> None:
    spec = default_session("quick")
    inputs = problem_inputs(spec)
    problem = inputs.problem
    result = solve_problem(problem)
    nv = problem.robot.nv
    weak = result.design.vector.copy()
    weak[1], weak[nv + 1] = 0.1, 2.0  # the shoulder: lightest motor, lowest ratio
    result = dataclasses.replace(result, design=Design.from_vector(weak))
    heavy = dataclasses.replace(problem, setup=dataclasses.replace(problem.setup, payload_mass=2.0))
    settings = dataclasses.replace(selection_settings(spec), workers=1)
    selection = select_components(
        heavy, result, inputs.catalogue, inputs.actuation.friction, settings=settings
    )
    shoulder = [r for r in selection.relaxations if r.joint == 1]
    assert shoulder, "the shoulder still has no pair on the co-design's motion"
    assert not shoulder[0].static, shoulder[0].describe()  # a pair holds it: not a static refusal
    reachable = reachable_pairs(
        inputs.catalogue.filter_motors(bare_only=True, selectable_only=True), inputs.catalogue,
        mass_bounds=problem.bounds.motor_mass, ratio_bounds=problem.bounds.gear_ratio,
        count=settings.neighbours, pairings=settings.extra_pairings,
    )  # fmt: skip
    strong = {(p.motor.part_number, p.gearhead.part_number) for p in reachable if p.torque > 11.0}
    screened = {(m.motor_part, m.gearhead_part) for m in selection.screened if m.joint == 1}
    assert screened & strong, "a pair that holds the shoulder was screened"
