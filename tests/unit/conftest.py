"""Fixtures the unit tests share."""

from __future__ import annotations

import pytest

from catalogues.loading import load_catalogue
from catalogues.records import Catalogue


@pytest.fixture(scope="module")
def catalogue() -> Catalogue:
    """The bundled catalogue (frozen: safe to share), loaded once per test module."""
    return load_catalogue()
