"""The energy split: exact against the reported energy, its mechanical part against Pinocchio.

Small problems (3 tasks, 12 points) for the four cases of Table I, with the default friction
model and with the load-dependent gear loss.
"""

from __future__ import annotations

import dataclasses

import pytest

from codesign.ocp.energy_split import mechanical_check
from codesign.studies.compare import compare_cases
from sessions import default_session, with_overrides
from sessions.runs.inputs import problem_inputs


@pytest.mark.parametrize("model", ["conservative", "efficiency"])
def test_split_sums_to_the_reported_energy(model: str) -> None:
    spec = with_overrides(default_session(), tasks=3, points=12)
    catalogue = dataclasses.replace(spec.catalogue, friction_model=model)
    inputs = problem_inputs(dataclasses.replace(spec, catalogue=catalogue))
    comparison = compare_cases(inputs.problem, workers=1)
    assert len(comparison.cases) == 4
    for case in comparison.cases:
        assert len(case.energy_splits) == len(inputs.problem.tasks)
        tasks = [(task, solve) for solve in case.solves for task in solve.tasks]
        for (task, solve), split, energy in zip(
            tasks, case.energy_splits, case.energy, strict=True
        ):
            assert abs(split.total - energy) < 1e-12, (case.case, split, energy)
            assert split.total == pytest.approx(task.energy, abs=1e-12)
            # The mechanical part, taken as the remainder, is the work into links and rotors
            # recomputed with pin.rnea (the gap is the solution's torque defect, ~1e-9 N m).
            direct = mechanical_check(
                inputs.robot, task, solve.actuators, payload_mass=inputs.setup.payload_mass
            )
            assert split.mechanical == pytest.approx(direct, abs=1e-6)
            assert split.copper > 0.0 and split.viscous > 0.0
            assert split.gear_coulomb > 0.0 and split.negative_discarded >= 0.0
        mean = case.mean_energy_split
        assert mean is not None and mean.total == pytest.approx(case.mean_energy, abs=1e-12)
