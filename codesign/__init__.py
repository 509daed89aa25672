"""codesign: the engine (robot, dynamics, actuation, tasks, problem, selection, simulation)."""
