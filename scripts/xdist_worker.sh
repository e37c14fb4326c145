#!/usr/bin/env bash
# One pytest-xdist worker (the Python that execnet starts) in its own private network namespace:
# loopback only, a private /dev/shm and its own PID space, as scripts/netns.sh gives the whole
# run.  Parallel workers' DDS participants never meet (no shared domain, ports or SHM
# segments), and a worker's node processes die with it.  scripts/test.sh passes it to pytest
# as  --tx N*popen//python=bash scripts/xdist_worker.sh <venv python>.
# VS_ROS_NETNS=0 (DDS allowed on the host network) runs the Python as is.
set -euo pipefail
py="$1"
shift
if [ "${VS_ROS_NETNS:-1}" = 0 ]; then
  exec "$py" "$@"
fi
exec unshare -n -m -p -f --mount-proc --kill-child sh -c \
  'mount -t tmpfs -o size=512m tmpfs /dev/shm && ip link set lo up && VS_ROS_IN_NETNS=1 exec "$@"' \
  vs_ros_worker "$py" "$@"
