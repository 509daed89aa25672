"""codesign.simulation: the closed-loop check of optimised trajectories (plant, settings, runs)."""
