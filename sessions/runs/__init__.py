"""sessions.runs."""
