"""Pilot tests of the Results tab's warnings (issue 16 item 13): the `(!)` of a Table I case is
explained, motor masses at their bounds are marked, and a task whose simulated energy is far
from its prediction is marked and explained with both figures.

The run is the recorded real run (every stage, one task); the test doctors three parts of its
outcome the way the real failures look (a case whose task stopped at the iteration limit, a
design at its bounds, a simulated energy three times the prediction) and replays it through the
app's own run flow.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from textual.message import Message
from textual.widgets import DataTable

from app.main import CodesignApp
from app.messages import RunFinished
from app.widgets.multistart_view import MultistartView
from app.widgets.run_warnings_view import UNUSABLE_NOTE, RunWarningsView
from codesign.model.design import Design
from codesign.model.tasks import random_tasks
from codesign.ocp.assembly import unusable_line
from codesign.ocp.results import SolveStatus
from codesign.studies.compare import Case
from codesign.studies.multistart import MultistartSpread
from codesign.studies.validation import validate_designs
from sessions.runs.pipeline import PipelineOutcome
from tests.tui.conftest import of_type, wait_for
from tests.tui.fake_runner import RecordedRun, ReplayRunner
from tests.tui.test_run_flow import main_screen


def doctored(outcome: PipelineOutcome) -> PipelineOutcome:
    """The outcome with a stopped baseline-TO task, a design at its bounds, a co-design task
    70 mm short of its target and a simulation that measured three times the predicted energy
    of its first task."""
    comparison = outcome.comparison
    assert comparison is not None and outcome.codesign is not None
    assert outcome.simulation is not None
    cases = []
    for case in comparison.cases:
        if case.case is Case.BASELINE_TO:
            solve = case.solves[0]
            line = unusable_line(solve.tasks[0].name, SolveStatus.MAX_ITER, "Maximum_Iter")
            solve = dataclasses.replace(solve, status=SolveStatus.MAX_ITER, warnings=(line,))
            case = dataclasses.replace(case, statuses=(SolveStatus.MAX_ITER,), solves=(solve,))
        cases.append(case)
    bounds = outcome.inputs.bounds
    nv = outcome.inputs.robot.nv
    masses = np.full(nv, 0.5 * sum(bounds.motor_mass))
    masses[0], masses[1] = bounds.motor_mass  # first joint at the floor, second at the ceiling
    design = Design(masses, np.full(nv, 10.0))
    reached, *rest = outcome.codesign.tasks
    missed = dataclasses.replace(reached, position_error=0.07, cost=reached.cost + 4900.0)
    first = outcome.simulation.tasks[0]
    tripled = dataclasses.replace(first, energy=3.0 * first.predicted_energy, saturation_time=0.0)
    simulation = dataclasses.replace(
        outcome.simulation, tasks=(tripled, *outcome.simulation.tasks[1:])
    )
    return dataclasses.replace(
        outcome,
        comparison=dataclasses.replace(comparison, cases=tuple(cases)),
        codesign=dataclasses.replace(outcome.codesign, design=design, tasks=(missed, *rest)),
        simulation=simulation,
    )


async def test_results_explain_the_bang_bounds_and_simulation_gaps(
    recorded_run: RecordedRun,
) -> None:
    outcome = doctored(recorded_run.outcome)
    runner = ReplayRunner(dataclasses.replace(recorded_run, outcome=outcome))
    messages: list[Message] = []
    app = CodesignApp(recorded_run.session, runner=runner)
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        await app.workers.wait_for_complete()
        await pilot.press("5")
        screen = main_screen(app)
        view = screen.query_one(RunWarningsView)
        text = "\n".join(view.lines)
        task = outcome.simulation.tasks[0]
        assert "Baseline design + TO (!)" in text and "max_iter" in text
        assert UNUSABLE_NOTE in str(view.render())
        joints = outcome.inputs.robot.joint_names
        assert f"{joints[0]}: motor mass" in text and "lower bound" in text
        assert f"{joints[1]}: motor mass" in text and "upper bound" in text
        assert f"simulated {task.energy:.3g} J against {task.predicted_energy:.3g} J" in text
        assert "use more points" in text, "the gap's cause is explained"
        design = screen.query_one("#results-design", DataTable)
        assert str(design.get_row_at(0)[1]).endswith("(!) min")
        assert "(!) max" in str(design.get_row_at(1)[1])
        assert "(!)" not in str(design.get_row_at(2)[1])
        cases = screen.query_one("#results-cases", DataTable)
        titles = [str(cases.get_row_at(i)[0]) for i in range(cases.row_count)]
        assert titles[1].endswith("(!)") and not titles[0].endswith("(!)")
        assert f"co-design: {outcome.codesign.tasks[0].name} missed its target by 70.0 mm" in text
        tasks = screen.query_one("#results-tasks", DataTable)
        assert str(tasks.get_row_at(1)[0]).endswith("(!) missed")  # row 0: the pinned mean
        simulated = screen.query_one("#results-simulation", DataTable)
        assert str(simulated.get_row_at(1)[0]).endswith("(!)")  # row 0: the pinned median


async def test_results_show_held_out_rows_and_the_multistart_spread(
    recorded_run: RecordedRun,
) -> None:
    """Table I gains a row per design validated on held-out tasks (solved here, for real), and
    the multistart line gives best, worst, their ratio and each start's design."""
    outcome = recorded_run.outcome
    inputs, codesign = outcome.inputs, outcome.codesign
    assert codesign is not None and codesign.design is not None
    held_out = random_tasks(inputs.robot, 1, seed=99)
    designs = [("baseline", inputs.initial_design), ("codesign", codesign.design)]
    validation = validate_designs(inputs.problem, held_out, designs, seed=99, workers=1)
    assert validation is not None
    other = Design(codesign.design.motor_mass * 0.9, codesign.design.gear_ratio)
    spread = MultistartSpread(
        starts=(inputs.initial_design, other),
        designs=(codesign.design, other),
        costs=(codesign.total_cost, 1.02 * codesign.total_cost),
        usable=(True, True),
        best_start=0,
        screen_points=6,
        refined_cost=codesign.total_cost,
    )
    shown = dataclasses.replace(
        outcome,
        comparison=dataclasses.replace(outcome.comparison, validation=validation),
        multistart=spread,
    )
    runner = ReplayRunner(dataclasses.replace(recorded_run, outcome=shown))
    messages: list[Message] = []
    app = CodesignApp(recorded_run.session, runner=runner)
    async with app.run_test(size=(120, 40), message_hook=messages.append) as pilot:
        await pilot.press("f5")
        await wait_for(pilot, lambda: bool(of_type(messages, RunFinished)), what="RunFinished")
        await app.workers.wait_for_complete()
        await pilot.press("5")
        screen = main_screen(app)
        cases = screen.query_one("#results-cases", DataTable)
        titles = [str(cases.get_row_at(i)[0]) for i in range(cases.row_count)]
        held = [t for t in titles if t.startswith("Held-out:")]
        assert len(held) == 2 and "baseline" in held[0] and "multi-task" in held[1]
        row = cases.get_row_at(titles.index(held[1]))
        assert float(row[3]) == pytest.approx(validation.row("codesign").mean_cost, rel=1e-3)
        text = str(screen.query_one(MultistartView).render())
        assert "Multistart: 2 starts" in text and "worst/best 1.0200" in text
        assert "screened at N_p = 6" in text and "start 1" in text
