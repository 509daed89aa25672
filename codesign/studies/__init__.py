"""codesign.studies: the paper's Table I comparison of four cases, and multistart co-designs."""
