#!/usr/bin/env bash
# README command 2: set up (with the test requirements) and run the whole test suite; the DDS
# tests run inside the private network namespace.  Extra arguments go to pytest.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${VS_ROS_VENV:-$here/.venv}"
bash "$here/scripts/setup.sh" --test
export AMENT_PREFIX_PATH="$venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
cd "$here"
exec bash "$here/scripts/netns.sh" "$venv/bin/python" -m pytest test -p no:cacheprovider -rs "$@"
