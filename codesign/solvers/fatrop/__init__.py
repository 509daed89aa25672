"""codesign.solvers.fatrop."""
