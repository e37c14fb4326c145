#!/usr/bin/env bash
# Set up a Python environment for vs_ros (idempotent; needs network only when something changes).
#   * with ROS 2 Jazzy sourced (rclpy importable): a venv that sees the system packages, and
#     only the non-ROS requirements are installed (rclpy is never pip-installed over ROS);
#   * without ROS: a venv with the pinned Jazzy wheels from PyPI (requirements.txt).
# Usage: scripts/setup.sh [--test]      (VS_ROS_VENV overrides the venv path, default .venv)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${VS_ROS_VENV:-$here/.venv}"
want_test=0
[ "${1:-}" = "--test" ] && want_test=1

python="${PYTHON:-python3}"
ros_sourced=0
if [ -n "${ROS_DISTRO:-}" ] && "$python" -c 'import rclpy' >/dev/null 2>&1; then
  ros_sourced=1
fi

reqs=("$here/requirements.txt")
[ $want_test = 1 ] && reqs+=("$here/requirements-test.txt")
# the editable install maps the packages found at install time: a new package re-installs
stamp_src="$(cat "${reqs[@]}" "$here/setup.py" "$here/setup.cfg" "$here/package.xml"
             (cd "$here" && find vs_ros -name __init__.py | sort); echo "ros=$ros_sourced")"
stamp_hash="$(printf '%s' "$stamp_src" | sha256sum | cut -c1-16)"
stamp="$venv/.vs_ros_setup_$stamp_hash"
link_ros_layout() {
  # `ros2 run vs_ros <node>` looks in <prefix>/lib/vs_ros (colcon puts the scripts there via
  # setup.cfg); for a venv prefix, link the console scripts there too, register the package in
  # the venv's ament index (AMENT_PREFIX_PATH=$venv finds it) and mirror share/vs_ros (real
  # directories: ros2 launch does not follow directory links).
  mkdir -p "$venv/lib/vs_ros" "$venv/share/ament_index/resource_index/packages"
  for n in sim_robot feature_extractor spherical_features controller compose jplus_learner video_camera; do
    ln -sf "$venv/bin/$n" "$venv/lib/vs_ros/$n"
  done
  touch "$venv/share/ament_index/resource_index/packages/vs_ros"
  rm -rf "$venv/share/vs_ros"
  mkdir -p "$venv/share/vs_ros"
  ln -s "$here/package.xml" "$venv/share/vs_ros/package.xml"
  (cd "$here" && find config launch -type f \( -name '*.yaml' -o -name '*.py' -o -name '*.xml' \) 2>/dev/null) |
    while read -r f; do
      mkdir -p "$venv/share/vs_ros/$(dirname "$f")"
      ln -s "$here/$f" "$venv/share/vs_ros/$f"
    done
  touch "$venv/AMENT_IGNORE" "$venv/COLCON_IGNORE"
}

compile_package() {
  # byte-compile vs_ros (only what changed): with PYTHONDONTWRITEBYTECODE set (as on this kind
  # of machine) nothing writes __pycache__, and every node process of a run or of the DDS
  # tests compiled all ~170 modules again (0.1-0.3 s of CPU per process)
  "$venv/bin/python" -m compileall -q "$here/vs_ros" > /dev/null || true
}

if [ -f "$stamp" ] && [ -x "$venv/bin/python" ]; then
  link_ros_layout
  compile_package
  exit 0   # already set up for exactly these requirements
fi

echo "[vs_ros setup] creating/updating $venv (ROS sourced: $ros_sourced)"
if [ ! -x "$venv/bin/python" ]; then
  if [ $ros_sourced = 1 ]; then
    "$python" -m venv --system-site-packages "$venv"
  else
    "$python" -m venv "$venv"
  fi
fi
pip=("$venv/bin/python" -m pip install --disable-pip-version-check -q)
"${pip[@]}" --upgrade pip setuptools wheel >/dev/null
for r in "${reqs[@]}"; do
  if [ $ros_sourced = 1 ]; then
    # keep the system ROS: drop the ros-jazzy-* wheels (and the -r include line)
    grep -v -E '^(ros-jazzy-|-r )' "$r" > "$venv/.reqs-no-ros.txt"
    "${pip[@]}" -r "$venv/.reqs-no-ros.txt"
  else
    "${pip[@]}" -r "$r"
  fi
done
"${pip[@]}" --no-deps --no-build-isolation -e "$here"

link_ros_layout
compile_package
rm -f "$venv"/.vs_ros_setup_*
touch "$stamp"
echo "[vs_ros setup] done"
