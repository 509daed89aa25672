"""codesign: the engine. Load a robot, state tasks, co-design its actuation, select real parts.

The names below are the engine's public API; the rooms they come from are layered downwards
(studies -> selection | simulation -> solvers -> ocp -> model, see README "Layout"):

    import codesign

    robot = codesign.load_robot("arm3")
    tasks = codesign.random_tasks(robot, 3, seed=7)
    catalogue = codesign.load_catalogue()
    actuation = codesign.actuation_from_catalogue(catalogue)
    problem = codesign.CodesignProblem(robot, tasks, actuation, initial_design, bounds, setup)
    result = codesign.solve_problem(problem)
    selection = codesign.select_components(problem, result, catalogue, friction)

README "Using the engine from Python" has the whole example. Each name is imported on first use
(module `__getattr__`), so `import codesign` stays cheap and a front end pays for CasADi and
Pinocchio only when it touches the engine.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from catalogues.errors import CatalogueError, CodesignError
    from catalogues.loading import load_catalogue
    from catalogues.records import Catalogue
    from codesign.errors import EnvironmentProblem, RobotModelError, SelectionError, TaskError
    from codesign.model.actuation import ActuatorParameters
    from codesign.model.bundled import bundled_robot_names
    from codesign.model.design import (
        Design,
        DesignBounds,
        ParametricActuation,
        actuation_from_catalogue,
    )
    from codesign.model.robot import RobotModel, load_robot
    from codesign.model.tasks import TaskSpec, random_tasks, validate_tasks
    from codesign.ocp.problem import CodesignProblem
    from codesign.ocp.results import IterationReport, SolveResult, SolveStatus, TaskTrajectory
    from codesign.ocp.setup import CostWeights, ProblemSetup, SolverOptions
    from codesign.ocp.transcription import Transcription
    from codesign.selection.bom import bom_csv, write_bom
    from codesign.selection.ranking import (
        Candidate,
        SelectionResult,
        SelectionSettings,
        select_components,
    )
    from codesign.simulation.closed_loop import simulate_result, simulate_trajectory
    from codesign.simulation.reports import SimulationReport, TaskSimulation
    from codesign.simulation.settings import SimulationSettings
    from codesign.solvers.solve import (
        evaluate_baseline,
        optimise_trajectories,
        solve_problem,
    )
    from codesign.studies.compare import Case, CaseComparison, CaseResult, compare_cases

_HOMES = {
    "catalogues.loading": "load_catalogue",
    "catalogues.records": "Catalogue",
    "catalogues.errors": "CodesignError CatalogueError",
    "codesign.errors": "RobotModelError TaskError SelectionError EnvironmentProblem",
    "codesign.model.actuation": "ActuatorParameters",
    "codesign.model.bundled": "bundled_robot_names",
    "codesign.model.design": "Design DesignBounds ParametricActuation actuation_from_catalogue",
    "codesign.model.robot": "RobotModel load_robot",
    "codesign.model.tasks": "TaskSpec random_tasks validate_tasks",
    "codesign.ocp.problem": "CodesignProblem",
    "codesign.ocp.results": "IterationReport SolveResult SolveStatus TaskTrajectory",
    "codesign.ocp.setup": "CostWeights ProblemSetup SolverOptions",
    "codesign.ocp.transcription": "Transcription",
    "codesign.selection.bom": "bom_csv write_bom",
    "codesign.selection.ranking": "Candidate SelectionResult SelectionSettings select_components",
    "codesign.simulation.closed_loop": "simulate_result simulate_trajectory",
    "codesign.simulation.reports": "SimulationReport TaskSimulation",
    "codesign.simulation.settings": "SimulationSettings",
    "codesign.solvers.solve": "solve_problem optimise_trajectories evaluate_baseline",
    "codesign.studies.compare": "Case CaseComparison CaseResult compare_cases",
}
"""The module of every public name; `__all__` lists the same names (a test keeps them equal)."""
_MODULE_OF = {name: module for module, names in _HOMES.items() for name in names.split()}

__all__ = [
    "ActuatorParameters",
    "Candidate",
    "Case",
    "CaseComparison",
    "CaseResult",
    "Catalogue",
    "CatalogueError",
    "CodesignError",
    "CodesignProblem",
    "CostWeights",
    "Design",
    "DesignBounds",
    "EnvironmentProblem",
    "IterationReport",
    "ParametricActuation",
    "ProblemSetup",
    "RobotModel",
    "RobotModelError",
    "SelectionError",
    "SelectionResult",
    "SelectionSettings",
    "SimulationReport",
    "SimulationSettings",
    "SolveResult",
    "SolveStatus",
    "SolverOptions",
    "TaskError",
    "TaskSimulation",
    "TaskSpec",
    "TaskTrajectory",
    "Transcription",
    "actuation_from_catalogue",
    "bom_csv",
    "bundled_robot_names",
    "compare_cases",
    "evaluate_baseline",
    "load_catalogue",
    "load_robot",
    "optimise_trajectories",
    "random_tasks",
    "select_components",
    "simulate_result",
    "simulate_trajectory",
    "solve_problem",
    "validate_tasks",
    "write_bom",
]


def __getattr__(name: str) -> Any:
    """Import a public name from its module on first use and keep it here."""
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module 'codesign' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
