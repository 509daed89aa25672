"""The engine packages must run without the UI: importing them pulls in no textual or typer."""

from __future__ import annotations

import subprocess
import sys

import pytest

ENGINE_MODULES = [
    "codesign",
    "catalogues",
    "sessions",
]


@pytest.mark.parametrize("package", ENGINE_MODULES)
def test_engine_package_imports_without_ui(package: str) -> None:
    probe = (
        "import importlib, pkgutil, sys\n"
        f"pkg = importlib.import_module({package!r})\n"
        "for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + '.'):\n"
        "    importlib.import_module(info.name)\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in {'textual', 'typer', 'app'})\n"
        "print(','.join(bad))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=False, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "", f"{package} imports UI modules: {done.stdout.strip()}"


def test_import_codesign_loads_no_numerical_library() -> None:
    """`import codesign` is cheap: the public names load their modules on first use."""
    probe = (
        "import sys\n"
        "import codesign\n"
        "heavy = {'casadi', 'pinocchio', 'numpy', 'catalogues'}\n"
        "print(','.join(sorted(m for m in sys.modules if m.split('.')[0] in heavy)))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=False, timeout=60
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "", f"import codesign loads {done.stdout.strip()}"
