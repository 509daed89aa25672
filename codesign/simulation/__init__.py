"""codesign.simulation.closed_loop."""
