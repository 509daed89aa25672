"""sessions: a designer session's TOML spec and its SQLite result store."""
