"""Index arithmetic of the fatrop stage chain: every variable and row belongs to one stage."""

from __future__ import annotations

import numpy as np
import pytest

from codesign.solvers.fatrop.layout import StageLayout
from codesign.solvers.fatrop.slots import chain_slots


@pytest.mark.parametrize(
    ("tasks", "points", "steps"), [(1, 8, 2), (3, 8, 2), (2, 12, 3), (3, 35, 2), (2, 6, 1)]
)
def test_stages_partition_the_variables_and_rows(tasks: int, points: int, steps: int) -> None:
    layout = StageLayout(3, tasks, points, steps)
    columns, rows = [], []
    for stage in range(layout.stages):
        index = np.array([stage])
        columns.append(layout.state_indices(index).ravel())
        columns.append(layout.control_indices(index, int(layout.controls[stage])).ravel())
        gap = layout.nx if stage < layout.stages - 1 else 0
        rows.append(layout.row_indices(index, gap + int(layout.path_counts[stage])).ravel())
    np.testing.assert_array_equal(np.sort(np.concatenate(columns)), np.arange(layout.size))
    np.testing.assert_array_equal(np.sort(np.concatenate(rows)), np.arange(layout.rows))
    structure = layout.fatrop_structure()
    assert structure["N"] == layout.stages - 1
    assert sum(structure["nx"]) + sum(structure["nu"]) == layout.size
    assert sum(structure["ng"]) + layout.nx * (layout.stages - 1) == layout.rows


def test_task_slots_cover_every_interval_once() -> None:
    layout = StageLayout(3, 2, 8, 2)  # 7 intervals: stages of 2, 2, 2 and 1
    assert layout.segments == (2, 2, 2, 1)
    for task in range(2):
        accelerations = layout.a(task)
        assert accelerations.shape == (7, 3)
        assert np.unique(accelerations).size == accelerations.size
        assert layout.q(task).shape == (layout.stages_per_task, 3)
        assert layout.design(task).shape == (layout.stages_per_task, 6)
    # the control that carries task 1's final time sits in task 0's boundary stage
    boundary = layout.boundary_stages[0]
    assert layout.next_duration(0) == layout.offsets[boundary] + layout.nx
    assert layout.controls[boundary] == 1 and layout.controls[-1] == 0


@pytest.mark.parametrize(
    ("tasks", "points", "steps"), [(1, 35, 2), (3, 8, 2), (2, 12, 5), (2, 6, 1)]
)
def test_the_kept_index_sets_are_the_layouts(tasks: int, points: int, steps: int) -> None:
    """`chain_slots` (kept per layout) holds what the layout's methods compute, read-only."""
    layout = StageLayout(3, tasks, points, steps, limited=2, carried=3)
    slots = chain_slots(layout)
    assert chain_slots(StageLayout(3, tasks, points, steps, limited=2, carried=3)) is slots
    np.testing.assert_array_equal(slots.stage_nodes, layout.task_start_nodes())
    for task, at in enumerate(slots.tasks):
        for name in ("q", "v", "a", "duration"):
            np.testing.assert_array_equal(getattr(at, name), getattr(layout, name)(task))
        np.testing.assert_array_equal(at.carried, layout.design(task))
        last = task == layout.tasks - 1
        assert at.next_duration == (None if last else layout.next_duration(task))
        assert not at.q.flags.writeable
    # Every node is a stage node or exactly one stage's k-th inner node.
    inner = np.concatenate([slots.stage_nodes, *slots.inner_nodes])
    np.testing.assert_array_equal(np.sort(inner), np.arange(points))
    for k, nodes in enumerate(slots.inner_nodes, start=1):
        assert all(node - k in slots.stage_nodes for node in nodes)
