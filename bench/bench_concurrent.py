"""
Concurrent loops on one machine: 1, 2, 4, 8 closed loops at 30 Hz VGA, each in its own namespace.

Run (inside the private network namespace, like every DDS benchmark):
``bash scripts/netns.sh .venv/bin/python bench/bench_concurrent.py [--quick]`` (about 3 min;
``--quick``: 1, 2, 4 loops, ~90 s).

Each loop is the four nodes of ``config/four_points_45deg.yaml`` at 640×480, realtime
30 Hz (:func:`bench_e2e.write_scenario`), started with
:class:`vs_ros.launcher.NodeProcesses` under the ROS namespace ``/loop<k>``
(``--ros-args -r __ns:=/loop<k>``; the parameter file's keys are the nodes' full
names), so no two loops share a topic.  One monitor process (this script's child,
rclpy's ``EventsExecutor``) subscribes to every loop's ``camera/pose`` and
``cmd_twist`` and measures, per loop, over the same window: frames and commands per
second, drops (frames without a command), and the stamp → twist latency p50/p99.
A loop *holds* 30 Hz when it renders ≥ 29.5 frames/s and drops < 1 %.  The floor is
one loop's latency floor measured first in the same run (:mod:`floor`: one DDS hop
of each message + the core work of each stage); p99s are printed as multiples of it.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

import bench_e2e  # noqa: E402, I100
from machine import machine_info  # noqa: E402


def write_namespaced(path: Path, ns: str, rate_hz: float) -> None:
    """Write the VGA scenario with its keys under ``/ns/`` (``/**`` → ``/ns/**``)."""
    tmp = path.with_suffix('.plain.yaml')
    bench_e2e.write_scenario(tmp, 640, 480, 'realtime', rate_hz)
    doc = yaml.safe_load(tmp.read_text())
    path.write_text(yaml.safe_dump({f'/{ns}/{k.lstrip("/")}': v for k, v in doc.items()},
                                   sort_keys=False))


def run_many(cfg: dict) -> dict:
    """Child: start ``cfg['loops']`` loops, monitor them for ``cfg['seconds']``, stop."""
    import rclpy
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from rclpy.experimental import EventsExecutor

    from vs_ros.launcher import NodeProcesses

    tmp = Path(cfg['tmp'])
    n = cfg['loops']
    rclpy.init(args=[])
    node = rclpy.create_node('bench_concurrent_monitor')
    clock = node.get_clock()
    st = [{'frames': {}, 'n_frames': 0, 'lat': [], 'first': None, 'first_pose': None}
          for _ in range(n)]
    measuring = {'on': False, 'draining': False}    # commands counted in both

    def key(s):
        return s.sec * 1_000_000_000 + s.nanosec

    def on_pose(i):
        def cb(msg):
            if st[i]['first_pose'] is None:
                st[i]['first_pose'] = time.monotonic()
            if measuring['on']:
                st[i]['frames'][key(msg.header.stamp)] = time.monotonic()
                st[i]['n_frames'] += 1
        return cb

    def on_cmd(i):
        def cb(msg):
            now = clock.now().nanoseconds
            if st[i]['first'] is None:
                st[i]['first'] = time.monotonic()
            k = key(msg.header.stamp)
            if (measuring['on'] or measuring['draining']) and k in st[i]['frames']:
                st[i]['lat'].append((now - k) * 1e-9)
        return cb

    procs = NodeProcesses()
    out = {'loops': n}
    qos = bench_e2e.monitor_qos()
    try:
        for i in range(n):
            ns = f'loop{i}'
            scen = tmp / f'{ns}_{n}.yaml'
            write_namespaced(scen, ns, cfg['rate_hz'])
            node.create_subscription(PoseStamped, f'/{ns}/camera/pose', on_pose(i), qos)
            node.create_subscription(TwistStamped, f'/{ns}/cmd_twist', on_cmd(i), qos)
            for name in bench_e2e.NODE_ORDER:
                procs.procs[f'{ns}/{name}'] = procs.start(
                    name, scen, tmp / f'logs_{n}_{ns}', extra=['-r', f'__ns:=/{ns}'])
                procs.procs.pop(name, None)
        ex = EventsExecutor()
        ex.add_node(node)
        # every loop's command and pose: the monitor discovers each loop's controller and
        # simulator separately (a window opened before a pose matched counted ~1.4 s without
        # frames, which read as a loop below 30 Hz)
        if not bench_e2e.spin_until(
                ex, lambda: all(s['first'] is not None and s['first_pose'] is not None
                                for s in st), cfg['startup_timeout'], procs):
            raise RuntimeError('not every loop commanded (and was seen) within the start-up '
                               'timeout')
        bench_e2e.spin_for(ex, 1.0)
        measuring['on'] = True
        t_open = time.monotonic()
        wall = bench_e2e.spin_for(ex, cfg['seconds'])
        measuring['on'], measuring['draining'] = False, True
        bench_e2e.spin_for(ex, bench_e2e.DRAIN_S)     # the window's last frames' commands
        measuring['draining'] = False
        rows = []
        for s in st:
            a = np.array(s['lat']) * 1e3
            fr = s['n_frames']
            rows.append({'fps': fr / wall, 'cps': len(a) / wall,
                         'gaps': bench_e2e.stamp_gaps(s['frames'], cfg['rate_hz']),
                         'edges': ((min(s['frames'].values()) - t_open,
                                    t_open + wall - max(s['frames'].values()))
                                   if s['frames'] else None),
                         'drop': 100.0 * (1.0 - len(a) / fr) if fr else float('nan'),
                         'p50': float(np.percentile(a, 50)) if a.size else float('nan'),
                         'p99': float(np.percentile(a, 99)) if a.size else float('nan')})
        out['rows'] = rows
        out['load'] = os.getloadavg()
    except Exception as exc:  # noqa: BLE001 - reported
        out['error'] = f'{type(exc).__name__}: {exc}'
    finally:
        procs.stop_all()
        node.destroy_node()
        rclpy.try_shutdown()
    return out


def main(argv=None) -> int:
    """Run 1, 2, 4, 8 loops one configuration after the other and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--seconds', type=float, default=8.0)
    ap.add_argument('--quick', action='store_true', help='1, 2 and 4 loops, 5 s windows')
    ap.add_argument('--loops', default='', help='comma-separated counts (default 1,2,4,8)')
    ap.add_argument('--rate', type=float, default=30.0)
    ap.add_argument('--one', help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.one:
        print(json.dumps(run_many(json.loads(a.one))))
        return 0
    counts = [int(x) for x in a.loops.split(',')] if a.loops else (
        [1, 2, 4] if a.quick else [1, 2, 4, 8])
    if a.quick:
        a.seconds = min(a.seconds, 5.0)
    print(machine_info())
    tmp = Path(tempfile.mkdtemp(prefix='vs_ros_bench_concurrent_'))
    print(f'{a.rate:g} Hz 640x480 loops, each in its own namespace; window {a.seconds:g} s; '
          f'logs in {tmp}')
    env = os.environ.copy()
    env.setdefault('VS_ROS_FASTDDS_PROFILE', '0')
    fcfg = {'name': 'concurrent', 'width': 640, 'height': 480, 'mode': 'realtime',
            'rate_hz': a.rate, 'tmp': str(tmp)}
    q = subprocess.run([sys.executable, str(ROOT / 'bench' / 'bench_e2e.py'), '--floor',
                        json.dumps(fcfg)], env=env, capture_output=True, text=True, timeout=240)
    try:
        floor = json.loads(q.stdout.strip().splitlines()[-1])['floor_ms']
        print(f'floor (this run, one loop: hops + work, bench/floor.py): {floor:.2f} ms')
    except (IndexError, KeyError, json.JSONDecodeError):
        floor = None
        print(f'floor: not measured ({q.stderr[-200:]}); rows compared with the 1-loop p50')
    for n in counts:
        cfg = {'loops': n, 'tmp': str(tmp), 'seconds': a.seconds, 'rate_hz': a.rate,
               'startup_timeout': 60.0 + 15.0 * n}
        p = subprocess.run([sys.executable, __file__, '--one', json.dumps(cfg)], env=env,
                           capture_output=True, text=True, timeout=a.seconds + 240 + 20 * n)
        try:
            res = json.loads(p.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            res = {'error': f'child failed rc={p.returncode}: {p.stderr[-300:]}'}
        if 'error' in res:
            print(f'{n} loop(s): ERROR {res["error"]}', flush=True)
            continue
        rows = res['rows']
        hold = sum(1 for r in rows if r['fps'] >= 0.983 * a.rate and r['drop'] < 1.0)
        p99 = max(r['p99'] for r in rows)
        fl = f' = {p99 / floor:.1f}x floor' if floor else ''
        print(f'{n} loop(s): {hold}/{n} hold {a.rate:g} Hz with < 1 % drops | worst p99 '
              f'{p99:7.2f} ms{fl} | load after {res["load"][0]:.1f}', flush=True)
        for i, r in enumerate(rows):
            gaps = f' ({r["gaps"]} frame periods without a frame)' if r.get('gaps') else ''
            if r.get('edges') and max(r['edges']) > 2.0 / a.rate:
                gaps += (' (no frame in the first {:.2f} s / the last {:.2f} s of the window)'
                         .format(*r['edges']))
            print(f'    loop{i}: frames {r["fps"]:5.1f}/s{gaps} cmds {r["cps"]:5.1f}/s drop '
                  f'{r["drop"]:5.1f}% p50 {r["p50"]:7.2f} p99 {r["p99"]:7.2f} ms', flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
