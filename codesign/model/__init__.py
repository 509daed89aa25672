"""codesign.model: the robot and its URDF check, symbolic dynamics, actuation, design, tasks."""
