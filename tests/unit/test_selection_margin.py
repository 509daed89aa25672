"""Item 2 of the selection: a pair over a limit only on the co-design's motion (within the
margin) is kept for re-optimisation under its ratings; one that cannot hold the static load is
dropped before any solve, whatever the margin."""

from __future__ import annotations

import dataclasses

import pytest

from catalogues.records import Catalogue, GearheadRecord, MotorRecord
from codesign.selection.feasibility import pair_rejections, screen_pair
from codesign.selection.loads import JointLoads
from codesign.selection.margins import Check
from codesign.selection.settings import REOPTIMISE_MARGIN, SelectionSettings
from codesign.selection.static_load import pair_static_torque


@pytest.fixture(scope="module")
def pair(catalogue: Catalogue) -> tuple[MotorRecord, GearheadRecord]:
    """500267 + 223084 (15.17:1), every limit lifted except a 22.5 N·m gearhead rating."""
    motor = dataclasses.replace(
        catalogue.motor("500267"),
        max_speed=1e9, nominal_torque=1e9, nominal_power=1e12, stall_torque=1e12,
    )  # fmt: skip
    gearhead = dataclasses.replace(
        catalogue.gearhead("223084"),
        intermittent_torque=22.5, continuous_torque=1e9, max_input_speed_intermittent=1e9,
    )  # fmt: skip
    return motor, gearhead


def _loads(peak: float, static: float) -> JointLoads:
    loads = JointLoads.from_arrays(1, "shoulder_pitch", [[peak, 0.0, 0.0]], [[0.0] * 3], ["t"])
    return dataclasses.replace(loads, static_torque=static, static_at="t start")


def test_the_default_margin_is_the_stated_one() -> None:
    assert SelectionSettings().limit_tolerance == REOPTIMISE_MARGIN == 0.3


def test_a_pair_over_its_rating_within_the_margin_is_kept(
    pair: tuple[MotorRecord, GearheadRecord],
) -> None:
    motor, gearhead = pair
    loads = _loads(27.0, 10.0)  # 20 % over 22.5 N·m on the co-design's motion
    (over,) = pair_rejections(loads, motor, gearhead)
    assert "peak joint torque 27 N·m exceeds" in over.reason
    dropped, margins = screen_pair(loads, motor, gearhead, tolerance=0.3)
    assert dropped == ()
    assert margins.margin(Check.GEARHEAD_PEAK_TORQUE).margin == pytest.approx(-0.2)  # type: ignore[union-attr]
    (beyond,) = screen_pair(_loads(30.0, 10.0), motor, gearhead, tolerance=0.3)[0]
    assert "peak joint torque 30 N·m" in beyond.reason  # 33 % over: beyond the margin


def test_a_pair_that_cannot_hold_the_static_load_is_dropped_whatever_the_margin(
    pair: tuple[MotorRecord, GearheadRecord],
) -> None:
    motor, gearhead = pair
    assert pair_static_torque(motor, gearhead) == (22.5, "gearhead rating")
    dropped, _ = screen_pair(_loads(27.0, 23.0), motor, gearhead, tolerance=0.3)
    reasons = sorted(r.reason for r in dropped)
    assert len(reasons) == 2, reasons  # the static load, and the peak it would then not forgive
    assert any(
        "gravity torque 23 N·m at t start" in r
        and "no motion can avoid it" in r
        and "(gearhead rating)" in r
        for r in reasons
    ), reasons
    assert any("peak joint torque 27 N·m" in r for r in reasons), reasons
