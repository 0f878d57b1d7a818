"""Every module of every package imports on its own, first, in a fresh interpreter.

A user's script may import any module first (``from tankcar_analysis.sweeps.study_measures
import growth_amplitudes``); a circular import between the sweep measure modules made that
an ImportError when their registry module had not been imported before.
"""

from __future__ import annotations

import importlib
import pkgutil
import subprocess
import sys

import pytest

from tankcar_cosim.pytest_plugin import needs_workspace

PACKAGES = (
    "tankcar_analysis",
    "tankcar_cosim",
    "tankcar_slosh",
    "tankcar_track",
    "tankcar_vehicle",
)

SCRIPT = """
import importlib, sys
failed = []
for name in sys.argv[1:]:
    for loaded in [m for m in sys.modules if m.startswith("tankcar_")]:
        del sys.modules[loaded]
    try:
        importlib.import_module(name)
    except Exception as error:
        failed.append(f"{name}: {type(error).__name__}: {error}")
print("\\n".join(failed))
sys.exit(1 if failed else 0)
"""


@needs_workspace
@pytest.mark.parametrize("package", PACKAGES)
def test_every_module_imports_first_on_its_own(package):
    root = importlib.import_module(package)
    names = [
        module.name
        for module in pkgutil.walk_packages(root.__path__, f"{package}.")
        if not module.name.endswith("__main__")
    ]
    assert len(names) >= 10, names
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, *names], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stdout + done.stderr
