"""Settings refusals name the fields a user edits, from the engine's real messages."""

from __future__ import annotations

import dataclasses

import pytest

from app.widgets.field_terms import in_field_terms
from codesign.errors import CodesignError
from sessions import default_session
from sessions.controller.edits import check_settings


def _refusal(**design: object) -> str:
    spec = default_session("quick")
    spec = dataclasses.replace(spec, design=dataclasses.replace(spec.design, **design))
    with pytest.raises(CodesignError) as refused:
        check_settings(spec, 3)
    return in_field_terms(refused.value.message)


def test_a_ratio_floor_above_the_initial_ratio_names_the_initial_ratio_field() -> None:
    message = _refusal(gear_ratio_bounds=(23.0, 100.0))
    assert message.startswith("Initial gear ratio 15 lies outside"), message
    assert "design." not in message and "[15.0, 15.0, 15.0]" not in message


def test_crossed_mass_bounds_name_the_min_and_max_fields() -> None:
    message = _refusal(motor_mass_bounds=(2.0, 1.0))
    assert message.startswith("Motor mass min/max [2.0, 1.0]"), message


def test_a_per_joint_list_of_different_values_is_kept() -> None:
    assert in_field_terms("design.initial_gear_ratio [15.0, 12.0]") == (
        "Initial gear ratio [15.0, 12.0]"
    )
