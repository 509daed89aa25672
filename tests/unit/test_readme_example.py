"""The README's "Using the engine from Python" example runs as written and prints what it shows."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from catalogues.loading import load_catalogue

ROOT = Path(__file__).resolve().parents[2]
SECTION = "## Using the engine from Python"
NUMBER = re.compile(r"\d+(?:\.\d+)?")


def _fenced_blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```$", text, flags=re.MULTILINE | re.DOTALL)


def readme_example() -> tuple[str, str]:
    """The section's Python block and the output block printed under it."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert SECTION in readme, f"README.md has no section {SECTION!r}"
    section = readme.split(SECTION, 1)[1].split("\n## ", 1)[0]
    code, output = _fenced_blocks(section, "python"), _fenced_blocks(section, "text")
    assert len(code) == 1 and len(output) == 1, "expected one python and one text block"
    return code[0], output[0]


def _shape(text: str) -> list[str]:
    """The lines with every number masked: what stays the same on any machine."""
    return [NUMBER.sub("#", line) for line in text.strip().splitlines()]


@pytest.fixture(scope="module")
def example_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[str, str]:
    code, shown = readme_example()
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
        cwd=tmp_path_factory.mktemp("readme"),  # the example needs no file of the checkout
        env=env,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout, shown


def test_readme_example_prints_the_output_shown_under_it(example_run: tuple[str, str]) -> None:
    printed, shown = example_run
    assert _shape(printed) == _shape(shown)


def test_readme_example_designs_within_bounds_and_picks_catalogue_parts(
    example_run: tuple[str, str],
) -> None:
    printed, _ = example_run
    assert printed.startswith("co-design: converged in ")
    masses = [float(m) for m in re.findall(r"motor (\d+\.\d+) kg", printed)]
    ratios = [float(n) for n in re.findall(r"gear ratio (\d+\.\d+)", printed)]
    assert len(masses) == len(ratios) == 3
    assert all(0.1 - 5e-3 <= m <= 1.0 + 5e-3 for m in masses)  # bounds, to the printed 2 digits
    assert all(1.0 <= n <= 100.0 for n in ratios)
    catalogue = load_catalogue()
    motors = {motor.part_number for motor in catalogue.motors}
    gearheads = {gearhead.part_number for gearhead in catalogue.gearheads}
    picked = re.findall(r"motor (\d+), gearhead (\d+)", printed)
    assert len(picked) == 3
    assert all(motor in motors and gearhead in gearheads for motor, gearhead in picked)
