"""codesign.selection.ranking."""
