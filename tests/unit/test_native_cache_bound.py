"""The compiled-library cache stays bounded: least recently used libraries go first."""

from __future__ import annotations

import os
from pathlib import Path

import casadi as ca
import pytest

from codesign.solvers import native


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("CODESIGN_CACHE_DIR", str(folder))
    monkeypatch.delenv("CODESIGN_NATIVE", raising=False)
    return folder


def scaled(factor: float) -> ca.Function:
    x = ca.SX.sym("x")
    return ca.Function("bound_scale", [x], [factor * x])


def test_a_used_library_survives_and_the_oldest_goes(
    cache: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(native, "MAX_LIBRARIES", 2)
    libraries = []
    for step, factor in enumerate((2.0, 3.0)):
        functions, library = native.compiled_library([scaled(factor)], "bound")
        assert library is not None and float(functions[0](1.0)) == factor
        os.utime(library, (1_000_000 + step, 1_000_000 + step))  # an order the clock can't blur
        libraries.append(library)
    native.compiled_library([scaled(2.0)], "bound")  # the older one is used again
    assert os.stat(libraries[0]).st_mtime > os.stat(libraries[1]).st_mtime
    assert libraries[0].exists() and libraries[1].exists()
    functions, third = native.compiled_library([scaled(5.0)], "bound")  # a compile prunes
    assert third is not None and float(functions[0](1.0)) == 5.0
    assert sorted(p.name for p in cache.glob("*.so")) == sorted([libraries[0].name, third.name])
