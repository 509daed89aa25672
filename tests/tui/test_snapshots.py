"""Snapshots of the main views at 80x24 and 120x40 (bundled example session, nothing running).

Review the SVGs in snapshot_report.html before running `pytest --snapshot-update`.
"""

from __future__ import annotations

import pytest
from textual.pilot import Pilot
from textual.widgets import Input

from app.main import CodesignApp

SIZES = [(80, 24), (120, 40)]


def _still(pilot: Pilot) -> None:
    """Stop cursors blinking so a snapshot does not depend on timing."""
    for field in pilot.app.query(Input):
        field.cursor_blink = False


@pytest.mark.parametrize("size", SIZES)
def test_robot_view(snap_compare, size: tuple[int, int]) -> None:
    """Robot tab: arm3 summary (3 joints, 0.620 kg structure, 0.25 kg payload), a "Payload
    frame... (p)" button, a joint table with limits in rad and degrees and actuator frames, the
    session notes; footer keys starting with "p Payload frame"."""
    assert snap_compare(CodesignApp(), terminal_size=size, run_before=_still)


@pytest.mark.parametrize("size", SIZES)
def test_tasks_view(snap_compare, size: tuple[int, int]) -> None:
    """Tasks tab: "50 tasks: 0 listed, 50 generated (seed 7, joint space)", the table of tasks
    with start and target, the key hint line, task keys (a e d c g) in the footer."""
    assert snap_compare(CodesignApp(), press=["2"], terminal_size=size, run_before=_still)


@pytest.mark.parametrize("size", SIZES)
def test_settings_view(snap_compare, size: tuple[int, int]) -> None:
    """Settings tab: a form of labelled fields (w_t 10, w_pos 1e+06, N_p 35, bounds...)."""
    assert snap_compare(CodesignApp(), press=["3"], terminal_size=size, run_before=_still)


@pytest.mark.parametrize("size", SIZES)
def test_run_view_idle(snap_compare, size: tuple[int, int]) -> None:
    """Run tab before any run: four ticked optional stages, Run and a disabled Cancel button,
    five stage rows saying idle, an empty log and an empty convergence chart."""
    assert snap_compare(CodesignApp(), press=["4"], terminal_size=size, run_before=_still)


@pytest.mark.parametrize("size", SIZES)
def test_results_view_empty(snap_compare, size: tuple[int, int]) -> None:
    """Results tab before a run: "No results yet", empty tables with their headers, an empty
    torque-speed chart saying there are no trajectories yet."""
    assert snap_compare(CodesignApp(), press=["5"], terminal_size=size, run_before=_still)


@pytest.mark.parametrize("size", SIZES)
def test_selection_view_not_run(snap_compare, size: tuple[int, int]) -> None:
    """Selection tab before a run: "Selection has not run: ..." and no empty sections."""
    assert snap_compare(CodesignApp(), press=["6"], terminal_size=size, run_before=_still)


@pytest.mark.parametrize("size", SIZES)
def test_history_view_unsaved(snap_compare, size: tuple[int, int]) -> None:
    """History tab of the unsaved example: the message that runs are stored once it is saved."""
    assert snap_compare(CodesignApp(), press=["7"], terminal_size=size, run_before=_still)


@pytest.mark.parametrize("size", SIZES)
def test_help_screen(snap_compare, size: tuple[int, int]) -> None:
    """Help (F1): a short introduction and the start of the table of keys, over the app."""
    assert snap_compare(CodesignApp(), press=["f1"], terminal_size=size, run_before=_still)
