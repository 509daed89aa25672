"""The robot view: joints with limits and actuator frames, payload, structural mass."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import VerticalScroll
from textual.message import Message
from textual.widgets import Button, DataTable, Static

from app.dialogs.error_dialog import ErrorDialog
from app.dialogs.frame_dialog import FrameDialog
from app.formatting import number, vector
from codesign.errors import CodesignError
from codesign.model.robot import RobotModel
from sessions import SessionSpec
from sessions.controller import payload_frames


def _limit(value: float) -> str:
    return "none" if not math.isfinite(value) else f"{value:.3f}"


def _degrees(value: float) -> str:
    return "none" if not math.isfinite(value) else f"{math.degrees(value):.0f}°"


def _range(low: float, high: float) -> str:
    """The joint range on two lines, rad over degrees (one line each was 97 columns in all)."""
    return f"{_limit(low)} to {_limit(high)}\n({_degrees(low)} to {_degrees(high)})"


class RobotPanel(VerticalScroll):
    """Shows the session's robot; `show` is called by the screen whenever the robot changes."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding(
            "p",
            "pick_payload_frame",
            "Payload frame",
            id="robot.payload_frame",
            tooltip="Pick the link that carries the payload",
        ),
    ]

    @dataclass
    class PayloadFrameChosen(Message):
        """The user picked a payload frame."""

        frame: str

    spec: SessionSpec | None = None

    def compose(self) -> ComposeResult:
        yield Static("", id="robot-summary", markup=False)
        yield Button("Payload frame... (p)", id="robot-payload-frame")
        table: DataTable[str] = DataTable(id="robot-joints", cursor_type="row", zebra_stripes=True)
        table.add_columns("Joint", "q range, rad", "v max, rad/s", "Actuator frame, at m")
        yield table
        yield Static("", id="robot-warnings", classes="warnings", markup=False)

    def show(self, spec: SessionSpec, robot: RobotModel | None) -> None:
        """Fill the view from the session and its loaded robot (None: the URDF failed)."""
        self.spec = spec
        summary = self.query_one("#robot-summary", Static)
        table = self.query_one("#robot-joints", DataTable)
        table.clear()
        warnings = self.query_one("#robot-warnings", Static)
        if robot is None:
            summary.update(
                f"URDF: {spec.robot.urdf}\nThe robot could not be loaded (see error); "
                "if its payload frame is missing, press p to pick one."
            )
            warnings.update("")
            return
        payload = robot.payload_anchor
        summary.update(
            f"Robot: {robot.name}    URDF: {spec.robot.urdf}\n"
            f"Actuated joints: {robot.nv}    Structural mass: {robot.structural_mass:.3f} kg\n"
            f"Payload: {number(spec.robot.payload_mass)} kg at frame '{payload.name}' "
            f"(offset {vector(payload.translation)} m on its body)"
            + (f"\nLocked joints: {', '.join(robot.locked_joints)}" if robot.locked_joints else "")
        )
        for index, name in enumerate(robot.joint_names):
            anchor = robot.actuator_anchors[index]
            table.add_row(
                name,
                _range(float(robot.q_min[index]), float(robot.q_max[index])),
                number(float(robot.v_max[index])),
                f"{anchor.name}\n{vector(anchor.translation)}",
                key=name,
                height=None,  # the range and the frame stack on two lines
            )
        notes = [f"! {warning}" for warning in robot.warnings]
        if spec.robot.notes:
            notes.append(" ".join(spec.robot.notes.split()))
        warnings.update("\n".join(notes))

    @on(Button.Pressed, "#robot-payload-frame")
    def _pick_pressed(self, event: Button.Pressed) -> None:
        event.stop()
        self.action_pick_payload_frame()

    def action_pick_payload_frame(self) -> None:
        """Offer the robot's links, leaf links first; the choice becomes the payload frame."""
        if self.spec is None:
            return
        robot_spec = self.spec.robot
        try:
            frames = payload_frames(self.spec)
        except CodesignError as error:
            self.app.push_screen(ErrorDialog.from_error("The robot's links cannot be read", error))
            return

        def chosen(frame: str | None) -> None:
            if frame is not None and frame != robot_spec.payload_frame:
                self.post_message(self.PayloadFrameChosen(frame))

        self.app.push_screen(FrameDialog(frames, robot_spec.payload_frame), chosen)
