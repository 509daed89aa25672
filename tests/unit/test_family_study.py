"""The family study: one co-design per motor family group, with the group's own fits and bounds."""

from __future__ import annotations

import math

import pytest

from catalogues.fits import fit_motors
from catalogues.loading import load_catalogue
from codesign.errors import TaskError
from sessions.runs.family_study import FAMILY_GROUPS, family_study_spec, group_bounds
from sessions.runs.inputs import problem_inputs, selection_settings
from sessions.runs.studies import (
    DEFAULT_VALUES,
    StudyKind,
    StudyResult,
    check_study_size,
    study_csv,
    study_point,
)
from sessions.spec import with_overrides
from sessions.toml_io import default_session


def test_every_group_of_the_study_can_be_selected_from() -> None:
    assert FAMILY_GROUPS[:7] == ("EC flat", "EC", "EC-4pole", "EC-i", "EC-max", "RE", "A-max")
    assert "ECX SPEED" not in FAMILY_GROUPS and "DCX" not in FAMILY_GROUPS
    assert DEFAULT_VALUES[StudyKind.FAMILIES] == tuple(float(i) for i in range(9))


def test_a_point_fits_and_selects_on_its_group_within_its_masses() -> None:
    spec = default_session("quick")
    point = family_study_spec(spec, FAMILY_GROUPS.index("RE"))
    assert point.catalogue.motor_families == ("RE",)
    assert selection_settings(point).motor_families == ("RE",)
    fits = fit_motors(load_catalogue(), ["RE"])
    assert point.design.motor_mass_bounds == (fits.mass_range[0], 1.0) == (0.48, 1.0)
    assert point.design.initial_motor_mass == 0.8
    inputs = problem_inputs(point)  # the bounds pass the engine's checks
    assert inputs.fits.motor_constant.count == 6


def test_bounds_stay_above_the_mass_where_a_fit_turns_negative() -> None:
    fits = fit_motors(load_catalogue(), ["EC"])  # stall torque crosses zero at 0.111 kg
    low, high = group_bounds(fits, (0.1, 1.0))
    assert low == pytest.approx(1.05 * fits.stall_torque.zero_mass, rel=1e-12)
    assert high == fits.mass_range[1] == 0.58
    assert all(float(fit(low)) > 0.0 for fit in fits.fits)
    with pytest.raises(TaskError, match=r"do not overlap design\.motor_mass_bounds"):
        group_bounds(fits, (0.6, 1.0))


def test_the_study_solves_one_point_per_group_and_labels_it() -> None:
    spec = with_overrides(default_session("quick"), tasks=1, points=8)
    check_study_size(spec, StudyKind.FAMILIES, workers=1)
    point = study_point(spec, StudyKind.FAMILIES, FAMILY_GROUPS.index("EC-i"))
    assert point.status == "converged", point.status
    assert point.label.startswith("EC-i (0.169-1 kg)")
    low, high = family_study_spec(spec, FAMILY_GROUPS.index("EC-i")).design.motor_mass_bounds
    assert all(low - 1e-6 <= m <= high + 1e-6 for m in point.motor_mass), (low, point.motor_mass)
    assert math.isfinite(point.mean_cost)
    result = StudyResult(StudyKind.FAMILIES, ("a", "b", "c"), (point,), None)
    header, row = study_csv(result).splitlines()
    assert header.startswith("value,family_group,status,iterations")
    assert row.startswith('3,"EC-i (0.169-1 kg)",converged,')
