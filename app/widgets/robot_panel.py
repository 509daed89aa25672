"""The robot view: joints with limits and actuator frames, payload, structural mass."""

from __future__ import annotations

import math

from textual.app import ComposeResult
from textual.containers import VerticalScroll
from textual.widgets import DataTable, Static

from app.formatting import number, vector
from codesign.robot import RobotModel
from sessions import SessionSpec


def _limit(value: float) -> str:
    return "none" if not math.isfinite(value) else f"{value:.3f} ({math.degrees(value):.0f}°)"


class RobotPanel(VerticalScroll):
    """Shows the session's robot; `show` is called by the screen whenever the robot changes."""

    def compose(self) -> ComposeResult:
        yield Static("", id="robot-summary", markup=False)
        table: DataTable[str] = DataTable(id="robot-joints", cursor_type="row", zebra_stripes=True)
        table.add_columns(
            "Joint", "q min, rad", "q max, rad", "v max, rad/s", "actuator frame", "at, m"
        )
        yield table
        yield Static("", id="robot-warnings", classes="warnings", markup=False)

    def show(self, spec: SessionSpec, robot: RobotModel | None) -> None:
        """Fill the view from the session and its loaded robot (None: the URDF failed)."""
        summary = self.query_one("#robot-summary", Static)
        table = self.query_one("#robot-joints", DataTable)
        table.clear()
        warnings = self.query_one("#robot-warnings", Static)
        if robot is None:
            summary.update(f"URDF: {spec.robot.urdf}\nThe robot could not be loaded (see error).")
            warnings.update("")
            return
        payload = robot.payload_anchor
        summary.update(
            f"Robot: {robot.name}    URDF: {spec.robot.urdf}\n"
            f"Actuated joints: {robot.nv}    Structural mass: {robot.structural_mass:.3f} kg\n"
            f"Payload: {number(spec.robot.payload_mass)} kg at frame '{payload.name}' "
            f"(offset {vector(payload.translation)} m on its body)"
            + (
                f"\nLocked joints: {', '.join(spec.robot.locked_joints)}"
                if spec.robot.locked_joints
                else ""
            )
        )
        for index, name in enumerate(robot.joint_names):
            anchor = robot.actuator_anchors[index]
            table.add_row(
                name,
                _limit(float(robot.q_min[index])),
                _limit(float(robot.q_max[index])),
                number(float(robot.v_max[index])),
                anchor.name,
                vector(anchor.translation),
                key=name,
            )
        notes = [f"! {warning}" for warning in robot.warnings]
        if spec.robot.notes:
            notes.append(" ".join(spec.robot.notes.split()))
        warnings.update("\n".join(notes))
