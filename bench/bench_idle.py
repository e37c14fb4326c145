"""
What a converged loop costs: each node's CPU once the controller reports ``converged`` (issue 32).

Run (inside the private network namespace, like every DDS benchmark):
``bash scripts/netns.sh .venv/bin/python bench/bench_idle.py [--mode lockstep|realtime]
[--window 20] [--tree /path/to/another/checkout]``.

The four nodes of ``config/four_points_45deg.yaml`` run as separate processes
(:class:`vs_ros.launcher.NodeProcesses`, a unique namespace, the Fast DDS
profile of ``vs-ros run``).  Once ``status`` says ``converged`` and one more
second has passed, each node's CPU is read from ``/proc/<pid>/stat``
(``utime + stime`` of its process group) over ``--window`` seconds: CPU-seconds
are what the node consumed, meaningful even on a loaded machine.  The frames
per second of the window are counted on ``camera/pose``.

**Floor**, measured in the same run and over the same window: a bare rclpy
node in its own process, spun exactly as the nodes spin
(:func:`vs_ros.nodes.runtime.spin` with :func:`~vs_ros.nodes.runtime.make_executor`),
with nothing to do -- what any idle ROS process costs here.  An idle loop's node
is judged by its ratio to that floor.

``--tree`` runs the nodes from another checkout (``PYTHONPATH``), e.g. main
before issue 32 (``git worktree add /tmp/main-before main``): the same bench,
before and after.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

from bench_e2e import cpu_seconds  # noqa: E402, I100
from machine import load_average, machine_info  # noqa: E402

NODES = ('sim_robot', 'feature_extractor', 'spherical_features', 'controller')

#: the floor: a node that does nothing, spun like the vs_ros nodes
FLOOR_NODE = """
import rclpy
from vs_ros.nodes.runtime import make_executor, spin, StopSignals
from rclpy.signals import SignalHandlerOptions
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
node = rclpy.create_node('idle_floor')
ex = make_executor()
ex.add_node(node)
with StopSignals() as stop:
    spin(ex, stop=stop)
node.destroy_node()
rclpy.try_shutdown()
"""


def main(argv=None) -> int:
    """Run the loop to convergence, then measure every node's CPU over the window."""
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    ap.add_argument('--window', type=float, default=20.0, help='measurement window (s)')
    ap.add_argument('--tree', type=Path, default=None,
                    help='run the nodes from this checkout (PYTHONPATH)')
    ap.add_argument('--config', type=Path, default=ROOT / 'config' / 'four_points_45deg.yaml')
    ap.add_argument('--timeout', type=float, default=180.0, help='to convergence (s)')
    args = ap.parse_args(argv)

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped
    from rclpy.executors import SingleThreadedExecutor

    from vs_ros.launcher import child_environment, namespaced_parameter_file, NodeProcesses
    from vs_ros.launcher import unique_namespace
    from vs_ros.ros.qos import RELIABLE, STATUS_OUT

    tmp = Path(tempfile.mkdtemp(prefix='bench_idle_'))
    ns = unique_namespace()
    overrides = {'sim_robot': {'mode': args.mode}} if args.mode != 'lockstep' else None
    params = namespaced_parameter_file(args.config, ns, tmp, overrides)
    if args.tree is not None:           # the children import vs_ros from that checkout
        os.environ['PYTHONPATH'] = str(args.tree.resolve()) + (
            os.pathsep + os.environ['PYTHONPATH'] if os.environ.get('PYTHONPATH') else '')
    tree = args.tree.resolve() if args.tree is not None else ROOT
    os.chdir(tree)      # `python -m` puts the working directory first on sys.path
    dirty = subprocess.run(['git', '-C', str(tree), 'status', '--porcelain', '--', 'vs_ros'],
                           capture_output=True, text=True).stdout.strip()
    rev = subprocess.run(['git', '-C', str(tree), 'log', '-1', '--format=%h %s'],
                         capture_output=True, text=True).stdout.strip()[:72]
    print(machine_info([f'nodes from: {tree} ({rev}{" + changes" if dirty else ""})',
                        f'mode: {args.mode}']))

    procs = NodeProcesses(namespace=ns)
    floor = subprocess.Popen([sys.executable, '-c', FLOOR_NODE, '--ros-args', '-r',
                              f'__ns:={ns}'], env=child_environment(),
                             start_new_session=True)
    ctx = rclpy.context.Context()
    rclpy.init(args=[], context=ctx)
    node = rclpy.create_node('bench_idle_monitor', namespace=ns, context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    seen = {'status': None, 'converged_at': None, 'poses': 0}

    def on_status(msg):
        values = {kv.key: kv.value for kv in msg.status[0].values}
        seen['status'] = values
        if values.get('status') == 'converged' and seen['converged_at'] is None:
            seen['converged_at'] = time.monotonic()

    def on_pose(msg):
        seen['poses'] += 1

    node.create_subscription(DiagnosticArray, 'status', on_status, STATUS_OUT)
    node.create_subscription(PoseStamped, 'camera/pose', on_pose, RELIABLE)
    try:
        for n in NODES:
            procs.start(n, params, tmp / 'logs')
        t0 = time.monotonic()
        while seen['converged_at'] is None:
            ex.spin_once(timeout_sec=0.05)
            if procs.dead():
                raise SystemExit(f'node(s) exited: {procs.dead()} (logs in {tmp / "logs"})')
            if time.monotonic() - t0 > args.timeout:
                raise SystemExit(f'not converged within {args.timeout:g} s: {seen["status"]}')
        print(f'converged {seen["converged_at"] - t0:.1f} s after start '
              f'(commands {seen["status"].get("commands")})')
        while time.monotonic() - seen['converged_at'] < 1.0:
            ex.spin_once(timeout_sec=0.05)
        groups = {n: p.pid for n, p in procs.procs.items()}
        groups['floor (bare rclpy node)'] = floor.pid
        before = {n: cpu_seconds(g) for n, g in groups.items()}
        poses0, commands0, w0 = seen['poses'], seen['status'].get('commands'), time.monotonic()
        while time.monotonic() - w0 < args.window:
            ex.spin_once(timeout_sec=0.05)
        wall = time.monotonic() - w0
        after = {n: cpu_seconds(g) for n, g in groups.items()}
        if procs.dead():
            raise SystemExit(f'node(s) exited during the window: {procs.dead()}')
        floor_cpu = max(after['floor (bare rclpy node)'] - before['floor (bare rclpy node)'],
                        1e-9)
        print(f'window {wall:.1f} s after convergence: {(seen["poses"] - poses0) / wall:.1f} '
              f'frames/s; status.commands {commands0} -> {seen["status"].get("commands")}; '
              f'status now {seen["status"].get("status")}')
        print(f'{"process":26s} {"CPU s":>8s} {"CPU %":>7s} {"x floor":>8s}')
        total = 0.0
        for n in groups:
            cpu = after[n] - before[n]
            if n in NODES:
                total += cpu
            print(f'{n:26s} {cpu:8.2f} {100 * cpu / wall:6.1f}% {cpu / floor_cpu:8.1f}')
        print(f'{"four nodes":26s} {total:8.2f} {100 * total / wall:6.1f}% '
              f'{total / floor_cpu:8.1f}')
        print(f'load average: {load_average()}')
    finally:
        procs.stop_all()
        floor.terminate()
        try:
            floor.wait(10)
        except subprocess.TimeoutExpired:
            floor.kill()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
