"""codesign.model."""
