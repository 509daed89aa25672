"""sessions.runs: a session run end to end: session -> engine inputs, the pipeline of stages,
studies, stage records, batch output files and the output-folder lock."""
