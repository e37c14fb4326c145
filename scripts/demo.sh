#!/usr/bin/env bash
# README command 1: set everything up, then run the closed-loop servo demo: the four nodes as
# separate processes over DDS servo the camera onto the four points from a 45° roll.
# Prints a one-line summary; exits non-zero if the loop did not converge.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${VS_ROS_VENV:-$here/.venv}"
bash "$here/scripts/setup.sh"
config="${1:-$here/config/four_points_45deg.yaml}"
shift || true
export AMENT_PREFIX_PATH="$venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
exec bash "$here/scripts/netns.sh" "$venv/bin/vs-ros" run "$config" "$@"
