"""codesign.solvers."""
