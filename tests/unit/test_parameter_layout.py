"""The stage chain's parameter layouts: what is packed is what the stage functions read."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from codesign.solvers.fatrop.parameter_layout import (
    ParameterLayout,
    actuator_blocks,
    boundary_layout,
    final_layout,
    interval_layout,
)


def test_packed_blocks_are_read_back_by_name() -> None:
    """Each column of a packed matrix, read through the layout's views, gives each block's
    value back: per-stage blocks their own column, shared blocks the same value everywhere."""
    nv, nx, steps, count = 3, 13, 2, 4
    layout = interval_layout(nv, nx, steps, actuator_blocks(nv))
    rng = np.random.default_rng(3)
    per_stage = {name: rng.normal(size=(size, count)) for name, size in layout.blocks[:4]}
    shared = {name: rng.normal(size=size) for name, size in layout.blocks[4:]}
    shared["payload"] = 0.25  # a scalar for a block of one
    matrix = layout.pack(count, per_stage | shared)
    assert matrix.shape == (layout.size, count)
    par = ca.SX.sym("par", layout.size)
    views = ca.Function("views", [par], list(layout.views(par).values()))
    for column in range(count):
        read = dict(zip(layout.slices(), views(matrix[:, column]), strict=True))
        for name, value in per_stage.items():
            np.testing.assert_array_equal(np.ravel(read[name]), value[:, column])
        for name, value in shared.items():
            np.testing.assert_array_equal(np.ravel(read[name]), np.ravel(value))


def test_layouts_list_the_terminal_blocks_last() -> None:
    nv, nx = 2, 9
    for layout in (boundary_layout(nv, nx), final_layout(nx)):
        assert [name for name, _ in layout.blocks[-4:]] == ["target", "weight", "w_t", "w_pos"]
    assert boundary_layout(nv, nx).size == 2 * nx + 2 * nv + 6
    assert final_layout(nx).size == nx + 6
    assert interval_layout(nv, nx, 2).size == 2 * nx + 2 * nv + 3


def test_a_missing_unknown_or_misshapen_block_is_refused() -> None:
    layout = ParameterLayout((("a", 2), ("b", 1)))
    with pytest.raises(ValueError, match="missing or unknown: \\['b'\\]"):
        layout.pack(3, {"a": np.zeros(2)})
    with pytest.raises(ValueError, match="missing or unknown: \\['c'\\]"):
        layout.pack(3, {"a": np.zeros(2), "b": 1.0, "c": 0.0})
    with pytest.raises(ValueError, match="block a: shape \\(2, 2\\)"):
        layout.pack(3, {"a": np.zeros((2, 2)), "b": 1.0})
    with pytest.raises(ValueError, match="layout has 3"):
        layout.views(ca.SX.sym("p", 4))
