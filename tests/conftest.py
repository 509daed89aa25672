"""Shared fixtures."""

from __future__ import annotations

import pytest

from codesign.model.robot import RobotModel, load_robot


@pytest.fixture(scope="session")
def arm3() -> RobotModel:
    return load_robot("arm3")
