"""The engine packages must run without the UI: importing them pulls in no textual or typer.

And `import codesign` alone stays cheap: its public names import their modules on first use.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

ENGINE_MODULES = [
    "codesign",
    "catalogues",
    "sessions",
]


def loaded_packages(imports: str, packages: set[str]) -> list[str]:
    """The modules of `packages` a fresh interpreter holds after running `imports`."""
    probe = (
        f"import sys\n{imports}\n"
        f"print(','.join(sorted(m for m in sys.modules if m.split('.')[0] in {packages!r})))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=False, timeout=120
    )
    assert done.returncode == 0, done.stderr
    return [name for name in done.stdout.strip().split(",") if name]


@pytest.mark.parametrize("package", ENGINE_MODULES)
def test_engine_package_imports_without_ui(package: str) -> None:
    every_module = (
        "import importlib, pkgutil\n"
        f"pkg = importlib.import_module({package!r})\n"
        "for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + '.'):\n"
        "    importlib.import_module(info.name)"
    )
    bad = loaded_packages(every_module, {"textual", "typer", "app"})
    assert bad == [], f"{package} imports UI modules: {bad}"


def test_import_codesign_loads_no_numerical_library() -> None:
    heavy = loaded_packages("import codesign", {"casadi", "pinocchio", "numpy", "catalogues"})
    assert heavy == [], f"import codesign loads {heavy}"
