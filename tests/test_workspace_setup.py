"""`make setup` is idempotent: a second run with nothing changed installs nothing and
leaves the installed workspace unchanged (issue: workspace, "make setup twice")."""

import hashlib
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _snapshot() -> dict[str, str]:
    """Content of the install tree (file hash or link target) and the venv's distributions."""
    state = {}
    for path in sorted((ROOT / "install").rglob("*")):
        key = str(path.relative_to(ROOT))
        if path.is_symlink():
            state[key] = "link:" + os.readlink(path)
        elif path.is_file():
            state[key] = hashlib.sha256(path.read_bytes()).hexdigest()
    site_packages = next((ROOT / ".venv" / "lib").glob("python3.*/site-packages"))
    for dist in sorted(site_packages.glob("*.dist-info")):
        state["venv:" + dist.name] = "installed"
    return state


@pytest.mark.skipif(not (ROOT / ".venv").is_dir(), reason="needs the PyPI setup (make setup)")
def test_second_setup_run_changes_nothing():
    before = _snapshot()
    result = subprocess.run(
        ["bash", str(ROOT / "scripts" / "setup_workspace.sh")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "requirements up to date" in result.stdout
    assert "rewrote build-machine include paths in 0 CMake file(s)" in result.stdout
    assert "workspace build up to date" in result.stdout  # colcon not run again
    after = _snapshot()
    changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
    assert changed == [], f"a second `make setup` changed: {changed[:20]}"


def test_setup_names_the_failing_step(tmp_path):
    """A failing step stops setup with a message that names the step."""
    env = dict(os.environ, PYTHON=str(tmp_path / "no-such-python"))
    # PYTHON that does not exist: the venv step fails when it is needed; make the script
    # need it by pointing it at a copy of the repo without a venv.
    copy = tmp_path / "repo"
    (copy / "scripts").mkdir(parents=True)
    (copy / "scripts" / "setup_workspace.sh").write_text(
        (ROOT / "scripts" / "setup_workspace.sh").read_text()
    )
    result = subprocess.run(
        ["bash", str(copy / "scripts" / "setup_workspace.sh")],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert result.returncode != 0
    assert 'step "create .venv" failed' in result.stderr, result.stderr
