"""codesign.ocp: the optimal control problem: setup, transcription, evaluation, results, size."""
