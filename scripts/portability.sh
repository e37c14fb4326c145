#!/usr/bin/env bash
# Run the core tests (no DDS) under every numpy CPU-feature level this machine can switch off
# and under another OpenBLAS kernel, and report each test whose outcome depends on them
# (issue 29: a test must not pass only on CPUs like the one it was written on).
#
#   scripts/portability.sh [TEST PATH …] [-- PYTEST ARGS …]
#
# Variants (scripts/portability_report.py variants): 'native' (nothing switched off, OpenBLAS
# picks its kernel), one per numpy dispatch level found on this CPU, highest first, with it and
# every level above it switched off (NPY_DISABLE_CPU_FEATURES; the last is numpy's baseline),
# and 'openblas-<kernel>' (OPENBLAS_CORETYPE: the next older kernel this CPU runs).  Each
# variant's run checks, in its own environment, which SIMD level and OpenBLAS kernel it got.
# An OPENBLAS_CORETYPE or NPY_DISABLE_CPU_FEATURES already in the caller's environment is
# noted and cleared: the reference run is the machine's own choice.
#
# Environment:
#   VS_ROS_PORTABILITY_TESTS  test paths when none are given (default: test/core)
#   VS_ROS_PORTABILITY_ONLY   variant names to run (space-separated; 'native' always runs)
#   VS_ROS_PORTABILITY_OUT    directory of the junit files and logs (default: a temp dir)
#   VS_ROS_VENV               the venv (default: .venv)
# Hypothesis runs derandomised (the 'ci' profile of test/conftest.py), so every variant
# draws the same examples.  Exit 0: no outcome depends on the variant; 1: some does (listed),
# or a variant could not run.  The core tests took ~20 min per variant on 2 busy cores:
# give a subset (e.g. test/core/geometry test/core/features) while developing.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${VS_ROS_VENV:-$here/.venv}"
py="$venv/bin/python"
cd "$here"

paths=()
extra=()
while [ $# -gt 0 ]; do
  if [ "$1" = -- ]; then shift; extra=("$@"); break; fi
  paths+=("$1"); shift
done
if [ ${#paths[@]} = 0 ]; then
  read -r -a paths <<< "${VS_ROS_PORTABILITY_TESTS:-test/core}"
fi
out="${VS_ROS_PORTABILITY_OUT:-$(mktemp -d /tmp/vs_ros_portability.XXXXXX)}"
mkdir -p "$out"

for v in OPENBLAS_CORETYPE NPY_DISABLE_CPU_FEATURES NPY_ENABLE_CPU_FEATURES; do
  if [ -n "${!v:-}" ]; then
    echo "[portability] note: $v=${!v} was set in the environment; cleared for the reference run"
    unset "$v"
  fi
done
export AMENT_PREFIX_PATH="$venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"

echo "[portability] machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "[portability] tests: ${paths[*]} ${extra[*]:-}; results in $out"
mapfile -t variants < <("$py" scripts/portability_report.py variants)
compare=()
for line in "${variants[@]}"; do
  IFS='|' read -r name disable core <<< "$line"
  if [ "$name" != native ] && [ -n "${VS_ROS_PORTABILITY_ONLY:-}" ] \
     && [[ " $VS_ROS_PORTABILITY_ONLY " != *" $name "* ]]; then
    continue
  fi
  env=()
  [ -n "$disable" ] && env+=("NPY_DISABLE_CPU_FEATURES=$disable")
  [ -n "$core" ] && env+=("OPENBLAS_CORETYPE=$core")
  got="$(env "${env[@]}" "$py" scripts/portability_report.py kernel 2>&1 || true)"
  echo "[portability] variant $name (${env[*]:-nothing switched off}): $got"
  if [ -n "$core" ] && [[ "$got" != *" $core"* ]]; then
    echo "[portability]   OPENBLAS_CORETYPE=$core did not take effect: variant skipped"
    continue
  fi
  t=$(date +%s)
  rc=0
  env "${env[@]}" "$py" -m pytest "${paths[@]}" -q -p no:cacheprovider \
    --hypothesis-profile=ci --junitxml="$out/$name.xml" "${extra[@]}" \
    > "$out/$name.log" 2>&1 || rc=$?
  echo "[portability]   $(tail -n 1 "$out/$name.log") (exit $rc, $(( $(date +%s) - t )) s; log $out/$name.log)"
  compare+=("$name=$out/$name.xml")
done
"$py" scripts/portability_report.py compare "${compare[@]}"
