"""Small CasADi functions compiled to C once per machine, with the SX originals as fallback.

The stage functions (`codesign.stage_functions`) are evaluated tens of thousands of times per
co-design; CasADi's SX virtual machine runs them several times slower than the same code
compiled. The generated C source is hashed, so a shared library is built once per distinct
function set (robot, actuation model, smoothing) and reused by every later process from the
cache directory. No compiler, or `CODESIGN_NATIVE=0`, means the SX functions are used as they
are: same numbers, slower.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

# -O1: the generated code is long straight-line arithmetic, which -O2 does not run faster
# (arm3 stage Hessian 5.6 ms per 875 stages either way) but compiles 1.5x (arm3, 0.9 MB of C:
# 4.4 s vs 6.4 s) to 4x (arm6, 4.7 MB: 16 s vs 68 s) slower.
COMPILE_FLAGS = ("-O1", "-shared", "-fPIC")
COMPILE_TIMEOUT_S = 300


def cache_directory() -> Path:
    """Where compiled libraries are kept: $CODESIGN_CACHE_DIR, else ~/.cache/codesign-tui."""
    configured = os.environ.get("CODESIGN_CACHE_DIR")
    if configured:
        return Path(configured)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "codesign-tui"


def native_enabled() -> bool:
    """Whether compiling is allowed and a C compiler is on the PATH."""
    if os.environ.get("CODESIGN_NATIVE", "1") == "0":
        return False
    return _compiler() is not None


def _compiler() -> str | None:
    for candidate in (os.environ.get("CC"), "cc", "gcc"):
        if candidate and shutil.which(candidate):
            return candidate
    return None


def _library(functions: Sequence[ca.Function], label: str) -> tuple[Path, str]:
    """Where the library of `functions` is (or would be) cached, and its C source."""
    generator = ca.CodeGenerator(f"{label}.c", {"with_header": False})
    for function in functions:
        generator.add(function)
    source = generator.dump()
    digest = hashlib.sha256(
        "\n".join([ca.__version__, " ".join(COMPILE_FLAGS), source]).encode()
    ).hexdigest()[:20]
    return cache_directory() / f"{label}_{digest}.so", source


def needs_compiling(functions: Sequence[ca.Function], label: str) -> bool:
    """Whether `compiled` would run the compiler for these functions (to say so first)."""
    return native_enabled() and not _library(functions, label)[0].exists()


def compiled(functions: Sequence[ca.Function], label: str) -> list[ca.Function]:
    """C versions of `functions` (same names and signatures), or the functions themselves.

    Falls back to the originals when no compiler is found or compiling fails; the result is
    the same either way, only slower.
    """
    compiler = _compiler()
    if compiler is None or os.environ.get("CODESIGN_NATIVE", "1") == "0":
        return list(functions)
    library, source = _library(functions, label)
    if not library.exists() and not _build(compiler, source, library):
        return list(functions)
    try:
        return [ca.external(function.name(), str(library)) for function in functions]
    except RuntimeError:
        return list(functions)


def _build(compiler: str, source: str, library: Path) -> bool:
    """Compile `source` into `library` atomically (parallel processes may race); True if built."""
    try:
        library.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=library.parent) as scratch:
            c_file = Path(scratch) / "stage.c"
            c_file.write_text(source)
            output = Path(scratch) / library.name
            done = subprocess.run(
                [compiler, *COMPILE_FLAGS, str(c_file), "-o", str(output), "-lm"],
                capture_output=True,
                timeout=COMPILE_TIMEOUT_S,
                check=False,
            )
            if done.returncode != 0:
                return False
            os.replace(output, library)
    except (OSError, subprocess.SubprocessError):
        return False
    return True
