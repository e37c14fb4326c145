"""
Run the loop on two "hosts": network namespaces joined by a veth pair.

Usage (as root, inside the private namespace of ``rosns``; the driver
re-executes itself under ``unshare -m`` so nothing it mounts is seen outside):

    two_hosts.py <params.yaml> <log_dir> [--delay-ms D] [--jitter-ms J] [--peers]

* ``cam`` (10.77.0.1): ``sim_robot`` (the camera) and ``feature_extractor``;
* ``robot`` (10.77.0.2): ``spherical_features``, ``controller`` and a monitor.

Each host also gets its own ``/dev/shm``, shared by its processes (Fast DDS
uses shared memory between the participants of one host).
``--delay-ms``/``--jitter-ms`` add ``tc netem`` delay on both ends of the veth.  ``--peers`` uses
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` + ``ROS_STATIC_PEERS`` (unicast
discovery) instead of the default multicast discovery.  Prints the monitor's
JSON plus the bytes that crossed the link.
"""

import argparse
import json
import os
from pathlib import Path
import signal
import subprocess
import sys

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
ADDR = {'cam': '10.77.0.1', 'robot': '10.77.0.2'}
DEV = {'cam': 'vs_cam0', 'robot': 'vs_rob0'}
NODES = {'cam': ('sim_robot', 'feature_extractor'),
         'robot': ('spherical_features', 'controller')}


class NetemUnavailable(RuntimeError):
    """The kernel has no netem qdisc (sch_netem)."""


def sh(*cmd):
    """Run a setup command; fail loudly."""
    subprocess.run(list(cmd), check=True)


def host_prefix(host: str) -> list:
    """Command prefix that runs in ``host`` with a private /dev/shm."""
    return ['ip', 'netns', 'exec', f'vs_{host}', 'unshare', '-m', 'sh', '-c',
            f'mount --bind /run/shm_{host} /dev/shm && exec "$@"', 'host']


def setup(a) -> None:
    """Create the two namespaces, the veth pair, addresses and optional netem."""
    sh('mount', '-t', 'tmpfs', 'tmpfs', '/run')    # private to this mount namespace
    for h in ADDR:      # one /dev/shm per host, shared by the processes of that host
        os.makedirs(f'/run/shm_{h}')
    for h in ADDR:
        sh('ip', 'netns', 'add', f'vs_{h}')
    sh('ip', 'link', 'add', DEV['cam'], 'type', 'veth', 'peer', 'name', DEV['robot'])
    for h in ADDR:
        sh('ip', 'link', 'set', DEV[h], 'netns', f'vs_{h}')
        sh('ip', '-n', f'vs_{h}', 'addr', 'add', f'{ADDR[h]}/24', 'dev', DEV[h])
        sh('ip', '-n', f'vs_{h}', 'link', 'set', 'lo', 'up')
        sh('ip', '-n', f'vs_{h}', 'link', 'set', DEV[h], 'up', 'multicast', 'on')
        if a.delay_ms > 0:
            r = subprocess.run(['ip', 'netns', 'exec', f'vs_{h}', 'tc', 'qdisc', 'add', 'dev',
                                DEV[h], 'root', 'netem', 'delay', f'{a.delay_ms:g}ms',
                                f'{a.jitter_ms:g}ms'], capture_output=True, text=True)
            if r.returncode:
                raise NetemUnavailable(r.stderr.strip())


def tx_bytes(host: str) -> int:
    """Bytes sent by ``host`` on its veth end."""
    out = subprocess.run(['ip', 'netns', 'exec', f'vs_{host}', 'cat',
                          f'/sys/class/net/{DEV[host]}/statistics/tx_bytes'],
                         capture_output=True, text=True, check=True).stdout
    return int(out.strip())


def main() -> int:
    """Entry point."""
    ap = argparse.ArgumentParser()
    ap.add_argument('params')
    ap.add_argument('log_dir')
    ap.add_argument('--delay-ms', type=float, default=0.0)
    ap.add_argument('--jitter-ms', type=float, default=0.0)
    ap.add_argument('--peers', action='store_true')
    ap.add_argument('--timeout', type=float, default=90.0)
    ap.add_argument('--inner', action='store_true', help=argparse.SUPPRESS)
    a = ap.parse_args()
    os.environ['PYTHONPATH'] = os.pathsep.join(
        [str(ROOT)] + [x for x in os.environ.get('PYTHONPATH', '').split(os.pathsep) if x])
    if not a.inner:      # a private mount namespace for /run/netns and the tmpfs mounts
        return subprocess.call(['unshare', '-m', '--propagation', 'private', sys.executable,
                                __file__, '--inner'] + sys.argv[1:])
    try:
        setup(a)
    except NetemUnavailable as exc:
        print(json.dumps({'converged': False, 'netem_unavailable': str(exc)}), flush=True)
        return 3
    log_dir = Path(a.log_dir)
    log_dir.mkdir(parents=True, exist_ok=True)
    procs = []
    try:
        for host, nodes in NODES.items():
            env = os.environ.copy()
            if a.peers:
                other = ADDR['robot' if host == 'cam' else 'cam']
                env.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_STATIC_PEERS=other)
            for n in nodes:
                log = open(log_dir / f'{n}.log', 'w')
                procs.append(subprocess.Popen(
                    host_prefix(host) + [sys.executable, '-m', f'vs_ros.nodes.{n}',
                                         '--ros-args', '--params-file', a.params],
                    stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True))
        env = os.environ.copy()
        if a.peers:
            env.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_STATIC_PEERS=ADDR['cam'])
        monitor = [sys.executable, str(HERE / 'monitor_loop.py'), a.params, str(a.timeout)]
        mon = subprocess.run(host_prefix('robot') + monitor, capture_output=True, text=True,
                             env=env)
        lines = [ln for ln in mon.stdout.splitlines() if ln.startswith('{')]
        out = json.loads(lines[-1]) if lines else {'converged': False, 'error': mon.stderr[-800:]}
        out.update(cam_tx_bytes=tx_bytes('cam'), robot_tx_bytes=tx_bytes('robot'),
                   delay_ms=a.delay_ms, jitter_ms=a.jitter_ms, peers=a.peers)
        print(json.dumps(out), flush=True)
        return 0 if out.get('converged') else 1
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGINT)
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


if __name__ == '__main__':
    raise SystemExit(main())
