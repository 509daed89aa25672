"""codesign.solvers.ipopt."""
