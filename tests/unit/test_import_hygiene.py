"""The engine packages must run without the UI: importing them pulls in no textual or typer.

And `import codesign` alone stays cheap: its public names import their modules on first use.
"""

from __future__ import annotations

import subprocess
import sys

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


def test_engine_packages_import_without_ui() -> None:
    """One fresh interpreter imports every module of each engine package in turn and notes the
    UI modules present after each (a new one is the package's doing; a fresh interpreter per
    package cost two more imports of the numerical stack, ~2 s each)."""
    ui = ("textual", "typer", "app")
    every_module = (
        "import importlib, pkgutil\n"
        f"for package in {ENGINE_MODULES!r}:\n"
        "    pkg = importlib.import_module(package)\n"
        "    for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + '.'):\n"
        "        importlib.import_module(info.name)\n"
        f"    ui = sorted(m for m in sys.modules if m.split('.')[0] in {ui!r})\n"
        "    print(package, '=', ','.join(ui))"
    )
    probe = f"import sys\n{every_module}\n"
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=False, timeout=120
    )
    assert done.returncode == 0, done.stderr
    found = dict(line.split(" = ", 1) for line in done.stdout.splitlines() if " = " in line)
    assert list(found) == ENGINE_MODULES, done.stdout
    for package, bad in found.items():
        assert bad.strip() == "", f"{package} imports UI modules: {bad.strip()}"


def test_import_codesign_loads_no_numerical_library() -> None:
    heavy = loaded_packages("import codesign", {"casadi", "pinocchio", "numpy", "catalogues"})
    assert heavy == [], f"import codesign loads {heavy}"
