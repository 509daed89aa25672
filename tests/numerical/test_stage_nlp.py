"""The co-design as a fatrop stage chain: exact derivatives, compiled code, the solve itself.

The stage NLP assembles its derivatives from per-stage blocks; they are checked here against
CasADi differentiating the whole assembled problem symbolically. The solve is checked against
the IPOPT formulation of the same co-design (`codesign.solvers.ipopt.builder`), an independent
transcription.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from codesign.model.design import Design
from codesign.model.tasks import random_tasks, validate_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveStatus
from codesign.ocp.transcription import Transcription
from codesign.solvers.description import describe
from codesign.solvers.fatrop import stage_nlp
from codesign.solvers.fatrop.builder import StageCodesign
from codesign.solvers.fatrop.parameters import stage_parameters
from codesign.solvers.fatrop.stage_functions import boundary_stage, final_stage, interval_stage
from codesign.solvers.fatrop.stage_nlp import StageKinds, StageNlp
from codesign.solvers.native import compiled, native_enabled
from codesign.solvers.solve import ProblemSetup, solve_problem
from sessions import default_session
from sessions.runs.inputs import problem_inputs
from tests.helpers import assert_stage_derivatives_exact


@pytest.fixture(scope="module")
def inputs():
    return problem_inputs(default_session("quick"))


@pytest.fixture(scope="module")
def chain(inputs):
    """A 3-task chain on 8 points: interval stages of 2 and 1 intervals, two boundaries."""
    setup = ProblemSetup(transcription=Transcription(points=8))
    tasks = validate_tasks(inputs.robot, random_tasks(inputs.robot, 3, seed=5))
    builder = StageCodesign(inputs.robot, tasks, setup, inputs.actuation, inputs.bounds)
    kinds = StageKinds(
        tuple(
            (steps, interval_stage(inputs.robot, inputs.actuation, setup.transcription, steps))
            for steps in (2, 1)
        ),
        boundary_stage(inputs.robot),
        final_stage(inputs.robot),
    )
    nlp = StageNlp(builder.layout, kinds)
    design = Design.uniform(3, 0.8, 15.0)
    actuators = inputs.actuation.for_design(design)
    description = describe(
        inputs.robot, tasks, setup, actuators, design_guess=design, bounds=inputs.bounds
    )
    x0, scale = builder.start_point(description)
    return builder, nlp, x0 / scale, stage_parameters(nlp, description, scale)


def test_assembled_derivatives_are_exact(chain) -> None:
    _builder, nlp, x_start, p = chain
    assert_stage_derivatives_exact(nlp, x_start, p)


def test_assembled_matrices_hold_no_structural_zeros(chain) -> None:
    """The Jacobian and Hessian carry the stage blocks' structural nonzeros only (what every
    evaluation copies), not dense blocks: their patterns are those of differentiating the whole
    assembled problem, plus the gap identities on x_{k+1}."""
    builder, nlp, _x, _p = chain
    problem, functions = nlp.functions()
    symbol = ca.SX.sym("x", builder.layout.size)
    oracle = ca.Function("oracle", [problem["x"], problem["p"]], [problem["f"], problem["g"]])
    f, g = oracle.expand()(symbol, ca.SX.sym("p", nlp.parameter_count))
    lam = ca.SX.sym("lam", builder.layout.rows)
    whole_jacobian = ca.jacobian(g, symbol).sparsity()
    whole_hessian = ca.hessian(f + ca.dot(lam, g), symbol)[0].sparsity()
    jacobian = functions["nlp_jac_g"].sparsity_out(1)
    hessian = functions["nlp_hess_l"].sparsity_out(1)
    assert jacobian == whole_jacobian
    assert hessian == whole_hessian
    dense_blocks = sum(group.kind.jacobian.numel_out(0) * group.count for group in nlp.groups)
    assert jacobian.nnz() < 0.6 * dense_blocks  # about 41 % of an interval block is nonzero


def test_threaded_evaluation_gives_the_serial_numbers(chain, monkeypatch) -> None:
    builder, nlp, x, p = chain
    monkeypatch.setattr(stage_nlp, "MIN_STAGES_PER_THREAD", 1)  # thread even these few stages
    threaded = StageNlp(builder.layout, nlp.kinds, threads=2)
    _, serial_functions = nlp.functions()
    _, threaded_functions = threaded.functions()
    inner = [f.class_name() for f in threaded_functions["nlp_hess_l"].find_functions()]
    assert "ThreadMap" in inner, "really threaded"
    lam = np.random.default_rng(4).normal(size=builder.layout.rows)
    for name, arguments in [
        ("nlp_f", [x, p]),
        ("nlp_g", [x, p]),
        ("nlp_grad_f", [x, p]),
        ("nlp_jac_g", [x, p]),
        ("nlp_hess_l", [x, p, 0.7, lam]),
    ]:
        serial = serial_functions[name].call(arguments)
        parallel = threaded_functions[name].call(arguments)
        for a, b in zip(serial, parallel, strict=True):
            assert np.array_equal(np.asarray(ca.densify(a)), np.asarray(ca.densify(b))), name


@pytest.mark.skipif(not native_enabled(), reason="no C compiler")
def test_compiled_stage_functions_match_the_sx_originals(inputs, tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("CODESIGN_CACHE_DIR", str(tmp_path))
    kind = interval_stage(inputs.robot, inputs.actuation, Transcription(), 2)
    originals = [kind.value, kind.jacobian, kind.gradient, kind.hessian]
    built = compiled(originals, "test_stage")
    assert list(tmp_path.glob("test_stage_*.so")), "the library is cached on disk"
    assert all(b.name() == o.name() and b is not o for b, o in zip(built, originals, strict=True))
    rng = np.random.default_rng(0)
    x, u = rng.uniform(0.5, 1.5, 13), rng.uniform(-1.0, 1.0, 6)
    par = rng.uniform(0.5, 1.5, kind.parameters.size)
    par[-1] = 1.0 / 11.0
    lam = rng.normal(size=kind.rows)
    for original, fast in zip(originals, built, strict=True):
        args = [x, u, par] + ([1.0, lam] if original.n_in() == 5 else [])
        for a, b in zip(original.call(args), fast.call(args), strict=True):
            a, b = np.asarray(ca.densify(a)), np.asarray(ca.densify(b))
            assert np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(a).max())


def test_fatrop_and_ipopt_reach_the_same_codesign(inputs) -> None:
    """Two transcriptions (stage chain / lifted sparse NLP) and two solvers, one optimum."""
    setup = ProblemSetup(transcription=Transcription(points=12))
    tasks = random_tasks(inputs.robot, 2, seed=11)
    start = Design.uniform(3, 0.8, 15.0)
    results = {}
    for solver in ("fatrop", "ipopt"):
        options = dataclasses.replace(setup.solver, codesign_solver=solver)
        results[solver] = solve_problem(
            CodesignProblem(
                inputs.robot,
                tuple(tasks),
                inputs.actuation,
                start,
                setup=dataclasses.replace(setup, solver=options),
            )
        )
    fatrop, ipopt = results["fatrop"], results["ipopt"]
    assert fatrop.status is SolveStatus.CONVERGED and ipopt.converged
    assert fatrop.return_code == "fatrop: Solve_Succeeded"
    assert fatrop.max_constraint_violation < 1e-6
    assert fatrop.max_dynamics_residual < 1e-9  # torques are the exact inverse dynamics
    assert fatrop.total_cost == pytest.approx(ipopt.total_cost, rel=2e-3)
    # The base ratio is nearly free on two tasks, so which solver stops lower is chance: without
    # the gearhead-strength rows fatrop ended at 15.9:1, 15.478, and IPOPT at 17.2:1, 15.490;
    # with them (inactive here: at most 0.31 of T_int) fatrop at 17.22:1, 15.4896, and IPOPT at
    # 17.18:1, 15.4864, 2.1e-4 lower. With the envelope strength law (25 % quantile) fatrop
    # stops at 12.3586 and IPOPT at 12.3417, 1.4e-3 lower. The other five components agree
    # within 2 %.
    assert fatrop.objective <= ipopt.objective * (1.0 + 2e-3)
    np.testing.assert_allclose(fatrop.design.vector, ipopt.design.vector, rtol=0.1, atol=0.01)
    np.testing.assert_allclose(
        np.delete(fatrop.design.vector, 3), np.delete(ipopt.design.vector, 3), rtol=0.05, atol=0.01
    )
    assert len(fatrop.iteration_log) == fatrop.iterations + 1  # the start is reported too


def test_a_cancelled_fatrop_solve_leaves_its_solver_usable(inputs) -> None:
    setup = ProblemSetup(transcription=Transcription(points=12))
    tasks = random_tasks(inputs.robot, 2, seed=11)
    start = Design.uniform(3, 0.8, 15.0)
    seen: list = []
    stopped = solve_problem(
        CodesignProblem(inputs.robot, tuple(tasks), inputs.actuation, start, setup=setup),
        on_iteration=seen.append,
        cancel=lambda: len(seen) >= 3,
    )
    assert stopped.status is SolveStatus.CANCELLED and stopped.iterations == 2
    assert len(stopped.tasks) == 2 and np.isfinite(stopped.objective)
    finished = solve_problem(
        CodesignProblem(inputs.robot, tuple(tasks), inputs.actuation, start, setup=setup)
    )
    assert finished.status is SolveStatus.CONVERGED


def test_a_fatrop_failure_is_solved_again_with_ipopt(inputs, monkeypatch) -> None:
    """fatrop rarely fails on these problems, so its (real) result is marked failed here."""
    real_solve = StageCodesign.solve

    def failing_solve(self, *args, **kwargs):
        result = real_solve(self, *args, **kwargs)
        return dataclasses.replace(result, status=SolveStatus.FAILED, return_code="fatrop: x")

    monkeypatch.setattr(StageCodesign, "solve", failing_solve)
    setup = ProblemSetup(transcription=Transcription(points=12))
    tasks = random_tasks(inputs.robot, 2, seed=11)
    seen: list = []
    result = solve_problem(
        CodesignProblem(
            inputs.robot, tuple(tasks), inputs.actuation, Design.uniform(3, 0.8, 15.0), setup=setup
        ),
        on_iteration=seen.append,
    )
    assert result.converged
    assert result.return_code == "Solve_Succeeded"  # IPOPT's own status string
    # each report names its solver: fatrop's, then IPOPT's from its own iteration 0
    solvers = [report.solver for report in seen]
    first_ipopt = solvers.index("ipopt")
    assert first_ipopt > 0 and set(solvers[:first_ipopt]) == {"fatrop"}
    assert set(solvers[first_ipopt:]) == {"ipopt"} and seen[first_ipopt].iteration == 0
    assert any("fatrop stopped with fatrop: x" in warning for warning in result.warnings)
