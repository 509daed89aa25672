"""One description, two layouts: IPOPT's NLP and fatrop's stage chain bound, start and scale alike.

The two transcriptions once computed their bounds separately and disagreed (continuous joints);
now both map one `ProblemDescription`. Here every quantity they share, read back from each
layout, must be the same: q and v at the stage nodes, a at every interval, T and gamma; except
the scales of v and a, which the chain takes alike for every task (`motion_scales`).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from codesign.model.design import Design
from codesign.model.tasks import random_tasks, validate_tasks
from codesign.ocp.transcription import Transcription
from codesign.solvers.description import describe
from codesign.solvers.fatrop.builder import StageCodesign
from codesign.solvers.fatrop.chain import motion_scales
from codesign.solvers.ipopt.builder import NlpBuilder
from codesign.solvers.solve import ProblemSetup, SolverOptions
from sessions import default_session
from sessions.runs.inputs import problem_inputs
from tests.helpers import DATA_DIR


@pytest.fixture(scope="module", params=["arm3", "arm3_continuous"])
def inputs(request):
    spec = default_session("quick")
    if request.param == "arm3_continuous":  # base yaw without limits: q bounds of +-inf
        urdf = DATA_DIR / "urdf" / "arm3_continuous.urdf"
        spec = dataclasses.replace(
            spec, robot=dataclasses.replace(spec.robot, urdf=str(urdf), urdf_path=urdf)
        )
    return problem_inputs(spec)


@pytest.mark.parametrize("lifted", [True, False])
def test_both_layouts_read_back_one_description(inputs, lifted: bool) -> None:
    robot, points = inputs.robot, 9  # stages of 2, 2, 2, 2 intervals, then the boundary
    setup = ProblemSetup(
        transcription=Transcription(points=points), solver=SolverOptions(lift_shared=lifted)
    )
    tasks = validate_tasks(robot, random_tasks(robot, 3, seed=5))
    design = Design.uniform(robot.nv, 0.8, 15.0)
    description = describe(
        robot,
        tasks,
        setup,
        inputs.actuation.for_design(design),
        design_guess=design,
        bounds=inputs.bounds,
    )
    nlp = NlpBuilder(robot, tasks, setup, actuation=inputs.actuation, bounds=inputs.bounds)
    chain = StageCodesign(robot, tasks, setup, inputs.actuation, inputs.bounds)
    pairs = {
        "bounds": (nlp.variable_bounds(description), chain.variable_bounds(description)),
        "start": (nlp.start_point(description), chain.start_point(description)),
    }
    ip, st, n = nlp.layout, chain.layout, robot.nv
    nodes = st.task_start_nodes()
    chain_scale = pairs["start"][1][1]
    v_scale, a_scale = motion_scales(description)
    for what, (ipopt_vectors, fatrop_vectors) in pairs.items():
        for index, (ipopt, fatrop) in enumerate(zip(ipopt_vectors, fatrop_vectors, strict=True)):
            # The chain scales speeds and accelerations alike across tasks (`motion_scales`).
            motion = not (what == "start" and index == 1)
            for i in range(len(tasks)):
                # Later tasks' starts are fixed by the chain's jump, not by bounds.
                first = 1 if what == "bounds" and i > 0 else 0
                blocks = ((ip.q(i), st.q(i)), (ip.v(i), st.v(i)))
                for block, slots in blocks if motion else blocks[:1]:
                    at_nodes = ipopt[block].reshape(points, n)[nodes]
                    np.testing.assert_array_equal(at_nodes[first:], fatrop[slots][first:])
                if motion:
                    a = ipopt[ip.a(i)].reshape(points - 1, n)
                    np.testing.assert_array_equal(a, fatrop[st.a(i)])
                else:
                    np.testing.assert_array_equal(chain_scale[st.v(i)], np.tile(v_scale, (5, 1)))
                    np.testing.assert_array_equal(chain_scale[st.a(i)], np.tile(a_scale, (8, 1)))
                duration = st.duration(0)[0] if i == 0 else st.next_duration(i - 1)
                assert ipopt[ip.duration(i)] == fatrop[duration]
            np.testing.assert_array_equal(ipopt[ip.design()], fatrop[st.design(0)[0]])
    lower, _ = pairs["bounds"][0]
    q_lower = lower[ip.q(0)].reshape(points, n)[1:]
    assert np.isinf(q_lower).all(axis=0).tolist() == [
        j not in robot.limited_joints for j in range(n)
    ]
