#!/usr/bin/env bash
# Run a command where DDS can only talk to itself: a private network namespace with loopback
# only, a private /dev/shm (Fast DDS names its shared-memory segments by port number) and its
# own PID namespace (no node outlives the command).  Needs root (or user namespaces).
# Already inside (VS_ROS_IN_NETNS=1): runs the command as is.  VS_ROS_NETNS=0 opts out, for a
# machine whose DDS traffic may leave it (e.g. a real robot network).
set -euo pipefail
if [ "${VS_ROS_IN_NETNS:-0}" = 1 ] || [ "${VS_ROS_NETNS:-1}" = 0 ]; then
  exec "$@"
fi
if ! command -v unshare >/dev/null || ! command -v ip >/dev/null; then
  echo "vs_ros: unshare and ip (util-linux, iproute2) are needed for the private network" \
       "namespace; set VS_ROS_NETNS=0 to run without it" >&2
  exit 2
fi
exec unshare -n -m -p -f --mount-proc --kill-child sh -c \
  'mount -t tmpfs -o size=512m tmpfs /dev/shm && ip link set lo up && VS_ROS_IN_NETNS=1 exec "$@"' \
  vs_ros_netns "$@"
