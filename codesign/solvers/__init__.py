"""codesign.solvers: the solve entry points; one solve template, monitor, status mapping and
cache; the two transcriptions (ipopt/, fatrop/) built from one problem description."""
