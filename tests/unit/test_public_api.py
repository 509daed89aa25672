"""The engine's public API in `codesign/__init__.py`: every name resolves, lazily, to its home."""

from __future__ import annotations

import dataclasses
import importlib

import numpy as np
import pytest

import codesign
from catalogues.errors import CatalogueError
from catalogues.loading import load_catalogue
from sessions import default_session, with_overrides
from sessions.runs.inputs import problem_inputs
from sessions.spec import SessionSpec


def test_every_public_name_is_listed_once_and_resolves_to_its_module() -> None:
    homes = codesign._MODULE_OF
    assert sorted(codesign.__all__) == sorted(homes)
    assert len(set(codesign.__all__)) == len(codesign.__all__)
    for name, module in homes.items():
        assert getattr(codesign, name) is getattr(importlib.import_module(module), name), name
    assert set(codesign.__all__) <= set(dir(codesign))


def test_an_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'solve'"):
        codesign.solve  # noqa: B018
    assert not hasattr(codesign, "pipeline")


def _actuators_at(actuation: codesign.ParametricActuation) -> list[tuple[float, ...]]:
    design = codesign.Design(np.array([0.15, 0.5, 0.9]), np.array([5.0, 20.0, 80.0]))
    return [dataclasses.astuple(actuator) for actuator in actuation.for_design(design)]


def _session_actuation(spec: SessionSpec) -> codesign.ParametricActuation:
    return problem_inputs(with_overrides(spec, tasks=1)).actuation


def test_actuation_from_the_catalogue_is_the_one_a_session_builds() -> None:
    catalogue = load_catalogue()
    built = codesign.actuation_from_catalogue(catalogue)
    session = _session_actuation(default_session())
    assert built.gearhead_mass == session.gearhead_mass
    assert _actuators_at(built) == _actuators_at(session)


def test_actuation_from_a_chosen_family_and_voltage_matches_the_session() -> None:
    spec = default_session()
    chosen = dataclasses.replace(
        spec.catalogue, motor_families=("EC 45 flat", "EC 60 flat"), voltages=(24.0, 36.0)
    )
    session = _session_actuation(dataclasses.replace(spec, catalogue=chosen))
    built = codesign.actuation_from_catalogue(
        load_catalogue(), motor_families=chosen.motor_families, voltages=chosen.voltages
    )
    assert _actuators_at(built) == _actuators_at(session)
    assert _actuators_at(built) != _actuators_at(
        codesign.actuation_from_catalogue(load_catalogue())
    )


def test_actuation_from_an_unknown_family_names_the_argument() -> None:
    with pytest.raises(CatalogueError, match="motor_families: unknown motor family 'EC 99'"):
        codesign.actuation_from_catalogue(load_catalogue(), motor_families=["EC 99"])
