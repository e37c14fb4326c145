#!/usr/bin/env bash
# README command 2: set up (with the test requirements) and run the whole test suite; the DDS
# tests run inside the private network namespace.  Extra arguments go to pytest.
# The tests run on VS_ROS_TEST_WORKERS pytest-xdist workers (default: the number of cores, at
# most 4), each in its own private network namespace (scripts/xdist_worker.sh), so parallel DDS
# tests never meet; VS_ROS_TEST_WORKERS=1 (or -n/-s/--pdb in the arguments) runs serially.
# VS_ROS_TEST_PATHS (default: test) narrows the run to some test folders (CI's 3.12 part).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${VS_ROS_VENV:-$here/.venv}"
bash "$here/scripts/setup.sh" --test
export AMENT_PREFIX_PATH="$venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
cd "$here"
workers="${VS_ROS_TEST_WORKERS:-$(nproc 2>/dev/null || echo 1)}"
[ "$workers" -gt 4 ] 2>/dev/null && workers=4
parallel=()
if [ "$workers" -gt 1 ] 2>/dev/null && "$venv/bin/python" -c 'import xdist' 2>/dev/null; then
  parallel=(--tx "${workers}*popen//python=bash $here/scripts/xdist_worker.sh $venv/bin/python"
            --dist loadgroup)
  for a in "$@"; do     # the caller chose (-n/--tx) or needs one process (-s, --pdb)
    case "$a" in -n|-n[0-9]*|--numprocesses*|--tx*|-s|--capture=no|--pdb|--trace) parallel=() ;; esac
  done
fi
read -r -a paths <<< "${VS_ROS_TEST_PATHS:-test}"
exec bash "$here/scripts/netns.sh" "$venv/bin/python" -m pytest "${paths[@]}" -p no:cacheprovider -rs \
  "${parallel[@]}" "$@"
