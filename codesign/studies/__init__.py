"""sessions.runs.studies."""
