"""Warnings known before any solve (the fits' range at the initial design, a baseline peak the
catalogue cannot give, the robot's own) are printed before the co-design starts, so a user can
stop a long run at once; they were printed only at its end. A real batch run, stopped with
SIGINT as soon as the co-design has started."""

from __future__ import annotations

from pathlib import Path

from tests.cli.test_batch_end_to_end import QUICK, command, interrupt_when

OUT_OF_RANGE = "motor mass 0.99 kg is outside the fitted range"


def test_the_inputs_warnings_come_before_the_first_stage(tmp_path: Path) -> None:
    session = tmp_path / "early.toml"
    text = QUICK.read_text(encoding="utf-8")
    session.write_text(
        text.replace("initial_motor_mass = 0.8", "initial_motor_mass = 0.99"), encoding="utf-8"
    )
    run = interrupt_when(
        command("--batch", session, "--workers", "1"), lambda line: "codesign: started" in line
    )
    lines = run.stderr.splitlines()
    started = lines.index("codesign: started")
    early = [line for line in lines[:started] if line.startswith("warning: ")]
    joints = ("base_yaw", "shoulder_pitch", "elbow_pitch")
    assert early == [
        f"warning: {joint}: design.initial_motor_mass: {OUT_OF_RANGE} 0.003 to 0.98 kg; the linear "
        "fits extrapolate there"
        for joint in joints
    ], lines[:started]
    assert not set(early) & set(lines[started:]), "said once, not again at the end"
