"""codesign.solvers.fatrop: the co-design as a chain of OCP stages for fatrop (layout, compiled
stage functions, assembled NLP, progress probe, start-point check)."""
