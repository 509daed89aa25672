"""The batch's progress lines: the decomposed co-design's outer iterations get their own header."""

from __future__ import annotations

import io

from rich.console import Console

from app.cli_progress import ITERATION_HEADER, OUTER_HEADER, ProgressPrinter
from codesign.ocp.results import IterationReport
from sessions.runs.pipeline import TASKS_AT_TRIAL_DESIGN, Stage, StageProgress
from sessions.runs.stage_outcomes import StageIteration, StagePhase


def _printed(solver: str) -> list[str]:
    out = io.StringIO()
    printer = ProgressPrinter(Console(file=out, width=80), interval=0.0)
    printer(StagePhase(Stage.CODESIGN, "solving", solver=solver))
    report = IterationReport(3, 399.99, 1.4e-7, 4.4e-5, float("nan"), 3.9e-4, 1.0)
    printer(StageIteration(Stage.CODESIGN, report))
    return out.getvalue().splitlines()


def test_outer_iterations_show_violation_projected_gradient_and_radius() -> None:
    lines = _printed("decomposed")
    assert lines[1] == f"codesign: {OUTER_HEADER}"
    assert lines[2].split()[1:] == ["3", "3.999900e+02", "1.40e-07", "4.40e-05", "3.90e-04"]


def test_a_solver_s_iterations_keep_the_ipopt_columns() -> None:
    lines = _printed("fatrop")
    assert lines[1] == f"codesign: {ITERATION_HEADER}"
    assert lines[2].split()[-1] == "0.00"  # alpha_pr in its 5-wide column


def test_the_tasks_within_an_outer_iteration_stay_out_of_the_batch_output() -> None:
    out = io.StringIO()
    printer = ProgressPrinter(Console(file=out, width=80), interval=0.0)
    printer(StageProgress(Stage.CODESIGN, 3, 50, TASKS_AT_TRIAL_DESIGN, within_iteration=True))
    printer(StageProgress(Stage.COMPARE, 3, 50, "Baseline design + TO, tasks"))
    assert out.getvalue().splitlines() == ["compare: Baseline design + TO, tasks (3/50 done)"]
