"""Test helpers: bundled robots, the real robots of example-robot-data, stage-NLP checks, a file
size limit (a full disk)."""

from __future__ import annotations

import dataclasses
import functools
import resource
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import casadi as ca
import numpy as np
import numpy.typing as npt

from catalogues.loading import load_catalogue
from codesign.model.design import Design, ParametricActuation, actuation_from_catalogue
from codesign.model.robot import RobotModel, load_robot
from codesign.model.tasks import TaskSpec
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.setup import ProblemSetup
from codesign.solvers.fatrop.stage_nlp import StageNlp

DATA_DIR = Path(__file__).parent / "data"


def example_robot_data_dir() -> Path | None:
    """Folder of example-robot-data's robots, if the package is installed."""
    for prefix in (Path(sys.prefix), Path(sys.base_prefix)):
        for candidate in prefix.glob(
            "lib/python3*/site-packages/cmeel.prefix/share/example-robot-data/robots"
        ):
            return candidate
    return None


# (urdf relative to example-robot-data/robots, payload frame, locked joints)
REAL_ROBOTS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0", ()),
    "panda": (
        "panda_description/urdf/panda.urdf",
        "panda_hand",
        ("panda_finger_joint1", "panda_finger_joint2"),
    ),
    "z1": ("z1_description/urdf/z1.urdf", "gripperStator", ("jointGripper",)),
}


def load_test_robot(name: str) -> RobotModel:
    """A bundled robot by name, or one of REAL_ROBOTS (skips when the package is missing)."""
    if name not in REAL_ROBOTS:
        return load_robot(name)
    root = example_robot_data_dir()
    assert root is not None, "example-robot-data (a test dependency) is not installed"
    relative, payload, locked = REAL_ROBOTS[name]
    return load_robot(root / relative, payload_frame=payload, locked_joints=locked)


def assert_stage_derivatives_exact(
    nlp: StageNlp, x_start: npt.NDArray[np.float64], p: npt.NDArray[np.float64]
) -> None:
    """The stage NLP's assembled derivatives (gradient, Jacobian, Lagrangian gradient and
    Hessian) equal CasADi's differentiation of the whole assembled problem, near x_start."""
    problem, functions = nlp.functions()
    rng = np.random.default_rng(3)
    x = x_start * (1.0 + 0.05 * rng.normal(size=x_start.size))
    lam, sigma = rng.normal(size=nlp.layout.rows), 0.7
    symbol = ca.SX.sym("x", x.size)
    oracle = ca.Function("oracle", [problem["x"], problem["p"]], [problem["f"], problem["g"]])
    f, g = oracle.expand()(symbol, p)
    lagrangian = sigma * f + ca.dot(lam, g)
    reference = ca.Function(
        "reference",
        [symbol],
        [ca.gradient(f, symbol), ca.jacobian(g, symbol), *reversed(ca.hessian(lagrangian, symbol))],
    )
    grad_f, jac_g, grad_l, hess_l = (np.asarray(ca.densify(v)) for v in reference(x))
    assert np.abs(np.asarray(functions["nlp_grad_f"](x, p)).ravel() - grad_f.ravel()).max() < 1e-9
    _, jacobian = functions["nlp_jac_g"](x, p)
    assert np.abs(np.asarray(ca.densify(jacobian)) - jac_g).max() < 1e-9
    gradient, hessian = functions["nlp_hess_l"](x, p, sigma, lam)
    scale = max(1.0, np.abs(hess_l).max())
    assert np.abs(np.asarray(gradient).ravel() - grad_l.ravel()).max() < 1e-9 * scale
    assert np.abs(np.asarray(ca.densify(hessian)) - hess_l).max() < 1e-12 * scale


@functools.cache
def _catalogue_actuation() -> ParametricActuation:
    return actuation_from_catalogue(load_catalogue())


def fixed_design_problem(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    setup: ProblemSetup | None = None,
    **setup_fields: object,
) -> CodesignProblem:
    """A problem for the fixed-design entry points (`optimise_trajectories`, `evaluate_baseline`
    with actuators, `simulate_result`, `select_components`), which read its robot, tasks and
    setup (`setup` with `setup_fields` replaced); its actuation model (the catalogue's fits)
    and initial design are there because every problem has them."""
    setup = dataclasses.replace(setup or ProblemSetup(), **setup_fields)
    design = Design.uniform(robot.nv, 0.8, 15.0)
    return CodesignProblem(robot, tuple(tasks), _catalogue_actuation(), design, setup=setup)


@contextmanager
def file_size_limit(limit: int) -> Iterator[None]:
    """Files this process writes may not grow beyond `limit` bytes: a full disk, as
    ``ulimit -f`` makes one (a write past it fails with EFBIG; Python ignores SIGXFSZ). Keep the
    block short: pytest's captured output is a file too."""
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
