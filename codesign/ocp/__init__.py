"""codesign.ocp."""
