#!/usr/bin/env bash
# `make setup`: from a bare machine with Python 3.11 to a built workspace.
#   1. create .venv (Python 3.11)
#   2. install the pinned requirements (skipped when they have not changed)
#   3. repair the ROS wheels' CMake exports (scripts/fix_ros_wheels.py)
#   4. colcon build --symlink-install
#   5. compile the vehicle's numba kernels once (python -m tankcar_vehicle.warm_up)
# Idempotent: a second run with nothing changed does no installing and finishes in seconds.
# A failing step stops the script with a message naming the step.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD"
STEP=""
trap 'status=$?; if [ $status -ne 0 ]; then echo "make setup: step \"$STEP\" failed (exit $status); see the output above" >&2; fi' EXIT

STEP="find Python 3.11"
PYTHON="${PYTHON:-}"
if [ -z "$PYTHON" ]; then
  for candidate in python3.11 python3; do
    if command -v "$candidate" >/dev/null 2>&1 &&
       "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
      PYTHON="$(command -v "$candidate")"; break
    fi
  done
fi
[ -n "$PYTHON" ] || { echo "make setup: Python 3.11 not found (set PYTHON=/path/to/python3.11)" >&2; exit 1; }

STEP="create .venv"
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
  echo "setup: creating .venv with $PYTHON"
  rm -rf .venv
  "$PYTHON" -m venv .venv
fi

STEP="install requirements"
STAMP=.venv/.tankcar-requirements.sha256
WANT="$(cat requirements/workspace.txt requirements/constraints.txt | sha256sum | cut -d' ' -f1)"
if [ ! -f "$STAMP" ] || [ "$(cat "$STAMP")" != "$WANT" ]; then
  echo "setup: installing pinned requirements (requirements/constraints.txt)"
  .venv/bin/python -m pip install --quiet --disable-pip-version-check \
    -r requirements/workspace.txt -c requirements/constraints.txt
  echo "$WANT" > "$STAMP"
else
  echo "setup: requirements up to date"
fi

STEP="repair the ROS wheels' CMake exports"
_ROS_WHEELS_BOOTSTRAP_COMPLETE= .venv/bin/python scripts/fix_ros_wheels.py .venv

STEP="colcon build"
mkdir -p log
set +u
# shellcheck source=env.sh
. scripts/env.sh
set -u
# The build is skipped when its inputs are unchanged: the manifests, build files, interface
# definitions and resources (content), the list of every file under src (a new module, script
# or data file that setup.py globs needs a build; an edited .py file does not, the install
# links to it), the venv's requirements and its Python. TANKCAR_REBUILD=1 forces a build.
BUILD_STAMP=install/.tankcar-build-inputs.sha256
build_inputs() {
  find src -type f -not -path '*/__pycache__/*' -not -path '*/.*' -not -name '*.pyc' \
    | LC_ALL=C sort
  find src -type f \( -name package.xml -o -name setup.py -o -name setup.cfg \
    -o -name CMakeLists.txt -o -name '*.cmake' -o -name '*.msg' -o -name '*.srv' \
    -o -name '*.action' -o -path '*/resource/*' \) -not -path '*/.*' -print0 \
    | LC_ALL=C sort -z | xargs -0 sha256sum
  cat "$STAMP"
  command -v python
}
BUILD_WANT="$(build_inputs | sha256sum | cut -d' ' -f1)"
if [ "${TANKCAR_REBUILD:-0}" != 1 ] && [ -f install/setup.bash ] && [ -f "$BUILD_STAMP" ] &&
   [ "$(cat "$BUILD_STAMP")" = "$BUILD_WANT" ]; then
  echo "setup: workspace build up to date (inputs unchanged; TANKCAR_REBUILD=1 forces a build)"
else
  rm -f "$BUILD_STAMP"
  colcon build --symlink-install --base-paths src --event-handlers console_cohesion- summary+ \
    --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$ROOT/.venv/bin/python" \
    > log/latest_setup_build.txt 2>&1 || { tail -n 60 log/latest_setup_build.txt >&2; exit 1; }
  tail -n 3 log/latest_setup_build.txt
  echo "$BUILD_WANT" > "$BUILD_STAMP"
fi

STEP="git hooks"
# the commit-message rule (subject under 72 characters, blank line, body) for developers
if git rev-parse --git-dir >/dev/null 2>&1 && [ -z "$(git config core.hooksPath)" ]; then
  git config core.hooksPath .githooks
fi

STEP="compile the vehicle's kernels"
# numba compiles on first call; doing it here keeps the first run (and its timing) warm.
# env.sh again: on a first build install/setup.bash did not exist when it was sourced above.
set +u
. scripts/env.sh
set -u
python -m tankcar_vehicle.warm_up --if-needed
STEP=""
echo "setup: done. Next: . scripts/env.sh"
