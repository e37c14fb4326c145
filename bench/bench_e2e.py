"""
End-to-end benchmark over DDS: the four nodes as separate processes, a monitor here.

Run (every process that calls ``rclpy.init`` must be in a private network namespace):
``bash scripts/netns.sh .venv/bin/python bench/bench_e2e.py --quick`` (about 2 min; without
``--quick`` 6–8 min).

Every row is printed with its **floor**, measured just before the row in the same
environment (executor, Fast DDS profile, image size, rate; :mod:`floor`): one DDS
hop of each message of the loop (image, measurements, features, twist) between two
processes that spin the nodes' executor, and the core work of each stage in-process.
In realtime rows that work is measured as the nodes pay it (:func:`floor.measure_work`
with ``gap``): each node's parts in order, once a frame, after an idle gap of the frame
period (at most ``PACE_MAX_S``) - on this VM the same call costs ~2x after any idle
gap of 1 ms or more (the extraction) and 4-10x for the features and control steps;
the back-to-back figures and the ratios to them are printed beside.  Lockstep rows,
whose nodes hardly idle, use the back-to-back work (the lower floor).
The latency floor is ``hop(image) + extraction + hop(meas) + features + hop(features) +
control + hop(twist)`` (medians); the row prints its p50 and p99 as multiples of it
(targets of issue 18: p99 ≤ 1.5× at 30 and 100 Hz VGA, no drops up to 100 Hz, lockstep
≥ 200 Hz).  **CPU per frame** of each node (``utime + stime`` over the window ÷ frames)
is printed beside its floor: the node's core work plus the conversion and
(de)serialisation of the messages it takes and sends (target ≤ 1.5×).

Beside the median floor, each row prints **the floor with its parts' own spread**
(:func:`floor.latency_floor_spread`: every hop's and stage's samples summed as
independent draws): its p99 is the p99 a loop that paid only its parts would have,
so ``latency p99 / this p99`` is the tail the loop adds of its own (its processes
meeting on the cores, messages it waits for that the floor does not count).  With
``--stages`` the monitor also takes each frame's measurements and features (more
work in the loop's window) and splits the latency into three **segments** (stamp →
measurements, → features, → command): p50, p99, and their mean over the slowest 2 %
of frames against all frames, i.e. where the tail accrues.

For each configuration (image size, ``sim_robot`` mode and rate, Fast DDS profile) the
benchmark writes a temporary copy of ``config/four_points_45deg.yaml`` with
``camera.width/height`` (principal point at the centre), ``mode`` and ``rate_hz``
changed, starts ``controller``, ``spherical_features``, ``feature_extractor`` and
``sim_robot`` with :class:`vs_ros.launcher.NodeProcesses` (each its own process and
process group), and runs a monitor node in a child process of this script (spinning
the nodes' executor, as the floor's receiver does) that subscribes to ``camera/pose``
(published by ``sim_robot`` with every frame, same stamp as the image) and
``cmd_twist``.  Once the first command has arrived it measures, for ``--seconds``
(and takes the commands of the window's last frames for ``DRAIN_S`` after it):

* **latency** of every command that answers a frame: monitor reception time −
  ``header.stamp`` of the twist, which the pipeline copies from the image header
  (so: render → publish image → extract → features → control → twist received);
* **rate**: frames published (pose messages) and commands received per second, and
  the fraction of frames that got no command (drops, incl. best-effort image losses);
* **CPU** per node: ``utime + stime`` from ``/proc/<pid>/stat`` over the window, summed
  over the node's process group, in % of one core; **memory**: ``VmRSS`` at the end.

Realtime mode renders at ``rate_hz`` whatever the loop does; lockstep renders the
next frame as soon as the command for the current one arrives, i.e. the loop's
maximum rate.  Profiles: ``shm`` = the shipped ``config/fastdds_shm.xml`` (a 32 MB
Fast DDS SHM segment), which the launcher sets for the node processes (not the
monitor) unless ``VS_ROS_FASTDDS_PROFILE=0``; ``default`` = Fast DDS's defaults.
Executors: ``events`` (rclpy's EventsExecutor, the nodes' default) or ``single``
(``SingleThreadedExecutor``, ``VS_ROS_EXECUTOR=single``).  ``--compare`` runs every
configuration with each (executor, profile) of :data:`COMPARE`, one after the other, so
the variants share the machine's load.

**Composed rows** (``composed``): the same VGA rows with the four nodes in one process
and one executor (``vs_ros.nodes.compose``, i.e. ``ros2 run vs_ros compose`` or
``vs-ros run --single-process``).  Their floor takes the image, measurements and
features hops between two nodes of one process
(:func:`floor.measure_hops_in_process`) and the twist hop between two processes (the
command leaves the composed process for the monitor); their CPU per frame is the one
process's against the four nodes' work+ser, and + the in-process transport of the
messages the loop sends.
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

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

# the node processes' thread limits (one OpenBLAS and one OpenCV thread, unless the user set
# them), before numpy and cv2 load: the floor measured here and every child inherit them
import vs_ros.nodes  # noqa: E402, F401, I100, I202

import numpy as np  # noqa: E402, I100
import yaml  # noqa: E402

import floor as floor_mod  # noqa: E402, I100
from machine import machine_info  # noqa: E402

CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'
NODE_ORDER = ('controller', 'spherical_features', 'feature_extractor', 'sim_robot')
CLK_TCK = os.sysconf('SC_CLK_TCK')
#: the monitor's history per topic: ~10 s of frames at 200 Hz (a reliable reader's KEEP_LAST
#: history overflows while its process stalls; the default 10 lost frames, which then read as
#: a slow loop)
MONITOR_DEPTH = 2000
#: after the window, how long the monitor still takes the commands of the window's frames (s)
DRAIN_S = 0.5
#: longest idle gap before each frame of the paced work (floor.measure_work)
PACE_MAX_S = 0.01


def monitor_qos():
    """Reliable, with a history the monitor cannot overflow while its process stalls."""
    from vs_ros.ros.qos import keep_last
    return keep_last(MONITOR_DEPTH)


def stamp_gaps(stamps, rate_hz: float) -> int:
    """Frame periods with no frame between the first and last stamp (ns) of a realtime window."""
    if rate_hz <= 0 or len(stamps) < 2:
        return 0
    t = np.sort(np.fromiter(stamps, dtype=np.int64)) * 1e-9
    return int(np.round(np.diff(t) * rate_hz).clip(min=1).sum() - (t.size - 1))


#: the loop's latency in three segments (``--stages``): stamp → measurements, → features,
#: → command
SEGMENTS = ('image+extract', 'features', 'control+twist')


def latency_segments(meas: dict, feat: dict, cmd: dict, worst: float = 2.0) -> dict | None:
    """
    Where the latency of the slowest frames accrues: each segment at p50 and in the worst.

    ``meas``, ``feat``, ``cmd``: stamp → seconds from the stamp to the reception of
    the frame's measurements, features and command.  Returns, in ms, the p50 and p99
    of each segment over the frames seen on all three, and the segments' means over
    the ``worst`` % of frames by total latency against their means over all frames
    (``n`` frames, ``n_worst`` in the tail); None without such frames.
    """
    keys = [k for k in cmd if k in meas and k in feat]
    if not keys:
        return None
    m = np.array([[meas[k], feat[k] - meas[k], cmd[k] - feat[k]] for k in keys]) * 1e3
    total = m.sum(axis=1)
    n_worst = max(1, int(round(len(keys) * worst / 100.0)))
    tail = m[np.argsort(total)[-n_worst:]]
    return {'n': len(keys), 'n_worst': n_worst,
            **{name: {'p50': float(np.median(m[:, i])), 'p99': float(np.percentile(m[:, i], 99)),
                      'mean': float(m[:, i].mean()), 'worst_mean': float(tail[:, i].mean())}
               for i, name in enumerate(SEGMENTS)}}


def spin_until(executor, done, timeout: float, procs) -> bool:
    """Spin until ``done()`` or ``timeout`` s; raise when a node process of ``procs`` exited."""
    t0 = time.monotonic()
    while not done() and time.monotonic() - t0 < timeout:
        executor.spin_once(timeout_sec=0.05)
        if procs.dead():
            raise RuntimeError(f'node(s) exited: {procs.dead()}')
    return done()


def spin_for(executor, seconds: float) -> float:
    """Spin ``executor`` for ``seconds`` of wall time; return the time actually spun."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < seconds:
        executor.spin_once(timeout_sec=0.01)
    return time.monotonic() - t0


# ------------------------------------------------------------------ /proc readings
def group_pids(pgid: int) -> list[int]:
    """Return the PIDs in process group ``pgid`` (a node and anything it re-exec'd/spawned)."""
    out = []
    for d in os.listdir('/proc'):
        if not d.isdigit():
            continue
        try:
            with open(f'/proc/{d}/stat') as f:
                fields = f.read().rsplit(')', 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid:       # field 5 (pgrp); fields[0] is field 3 (state)
            out.append(int(d))
    return out


def cpu_seconds(pgid: int) -> float:
    """Return utime + stime of the process group, in seconds."""
    total = 0
    for pid in group_pids(pgid):
        try:
            with open(f'/proc/{pid}/stat') as f:
                fields = f.read().rsplit(')', 1)[1].split()
            total += int(fields[11]) + int(fields[12])   # fields 14, 15: utime, stime
        except OSError:
            pass
    return total / CLK_TCK


def rss_mb(pgid: int) -> float:
    """Sum of ``VmRSS`` over the process group, MB."""
    total = 0
    for pid in group_pids(pgid):
        try:
            with open(f'/proc/{pid}/status') as f:
                for line in f:
                    if line.startswith('VmRSS:'):
                        total += int(line.split()[1])
        except OSError:
            pass
    return total / 1024.0


# ------------------------------------------------------------------ one configuration
def write_scenario(path: Path, width: int, height: int, mode: str, rate_hz: float) -> None:
    """Write the 45° scenario at another image size / mode / rate."""
    doc = yaml.safe_load(CONFIG.read_text())
    sp = doc['sim_robot']['ros__parameters']
    scale = width / 640.0
    sp.update({'camera.width': width, 'camera.height': height,
               'camera.u0': (width - 1) / 2.0, 'camera.v0': (height - 1) / 2.0,
               'camera.fu': 500.0 * scale, 'camera.fv': 500.0 * scale,
               'mode': mode, 'rate_hz': float(rate_hz),
               # the loop's throughput after convergence too: no idle heartbeat (issue 32's
               # idling is measured by bench_idle.py)
               'idle_rate_hz': 0.0,
               'render.dot_radius_px': 4.0 * scale, 'render.mark_radius_px': 6.0 * scale})
    path.write_text(yaml.safe_dump(doc, sort_keys=False))


def run_one(cfg: dict) -> dict:
    """Child process: start the nodes, monitor, measure, stop; return the figures."""
    import rclpy
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from vs_ros.launcher import NodeProcesses
    from vs_ros.nodes.runtime import make_executor

    qos = monitor_qos()
    tmp = Path(cfg['tmp'])
    scen = tmp / f'scenario_{cfg["name"]}.yaml'
    write_scenario(scen, cfg['width'], cfg['height'], cfg['mode'], cfg['rate_hz'])
    rclpy.init(args=[])
    node = rclpy.create_node('bench_e2e_monitor')
    clock = node.get_clock()
    frames: dict[int, float] = {}
    lat: list[float] = []
    # frames are counted while 'measuring'; their commands while 'measuring' or 'draining'
    state = {'measuring': False, 'draining': False, 'first_cmd': None, 'first_pose': None,
             'frames': 0, 'cmds': 0, 'other': 0}

    def key(stamp) -> int:
        return stamp.sec * 1_000_000_000 + stamp.nanosec

    def on_pose(msg):
        if state['first_pose'] is None:
            state['first_pose'] = time.monotonic()
        if state['measuring']:
            frames[key(msg.header.stamp)] = 1.0
            state['frames'] += 1

    def on_cmd(msg):
        now = clock.now().nanoseconds
        if state['first_cmd'] is None:
            state['first_cmd'] = time.monotonic()
        if not (state['measuring'] or state['draining']):
            return
        k = key(msg.header.stamp)
        if k in frames:
            lat.append((now - k) * 1e-9)
            lat_by_frame[k] = lat[-1]
            state['cmds'] += 1
        else:
            state['other'] += 1       # answers a frame from before the window, or watchdog

    # --stages: stamp → reception of each frame's measurements and features (s), by stamp
    stage_lat: dict[str, dict[int, float]] = {'measurements': {}, 'features': {}}
    lat_by_frame: dict[int, float] = {}

    def on_stage(topic):
        def cb(msg):
            k = key(msg.header.stamp)
            if (state['measuring'] or state['draining']) and k in frames:
                stage_lat[topic][k] = (clock.now().nanoseconds - k) * 1e-9
        return cb

    if cfg.get('stages'):
        from sensor_msgs.msg import JointState
        for topic in stage_lat:
            node.create_subscription(JointState, topic, on_stage(topic), qos)
    node.create_subscription(PoseStamped, 'camera/pose', on_pose, qos)
    node.create_subscription(TwistStamped, 'cmd_twist', on_cmd, qos)
    # the nodes' executor, as the floor's receiver spins it (bench/floor.py): a monitor on
    # the SingleThreadedExecutor took 8-16 % of a core from the loop and measured its
    # latency with a slower reception than the floor's
    ex = make_executor()
    ex.add_node(node)
    procs = NodeProcesses()
    out = dict(cfg)
    try:
        for n in (('compose',) if cfg.get('compose') else NODE_ORDER):
            procs.start(n, scen, tmp / f'logs_{cfg["name"]}')
        # a command and a pose: the monitor discovers the controller and the simulator
        # separately (a window opened before the pose matched counted ~1.4 s of no frames)
        if not spin_until(ex, lambda: state['first_cmd'] is not None
                          and state['first_pose'] is not None,
                          cfg['startup_timeout'], procs):
            raise RuntimeError('no command and pose within the start-up timeout')
        spin_for(ex, 1.0)                              # let the loop settle
        pg = {n: p.pid for n, p in procs.procs.items()}
        cpu0 = {n: cpu_seconds(pid) for n, pid in pg.items()}
        mon0 = time.process_time()
        state['measuring'] = True
        wall = spin_for(ex, cfg['seconds'])
        state['measuring'], state['draining'] = False, True
        cpu1 = {n: cpu_seconds(pid) for n, pid in pg.items()}
        mon1 = time.process_time()
        # the commands of the window's last frames arrive after it: wait for them (they
        # counted as drops before, ~1 frame per row: 0.1-0.4 %)
        spin_for(ex, DRAIN_S)
        state['draining'] = False
        out['cpu_pct'] = {n: 100.0 * (cpu1[n] - cpu0[n]) / wall for n in pg}
        out['cpu_s'] = {n: cpu1[n] - cpu0[n] for n in pg}
        out['cpu_pct']['monitor'] = 100.0 * (mon1 - mon0) / wall
        out['rss_mb'] = {n: rss_mb(pid) for n, pid in pg.items()}
        out['wall'] = wall
        out['frames'] = state['frames']
        out['stamp_gaps'] = stamp_gaps(frames, cfg['rate_hz'] if cfg['mode'] == 'realtime' else 0)
        out['cmds'] = state['cmds']
        out['other_cmds'] = state['other']
        a = np.array(lat) * 1e3
        out['lat_ms'] = ({'p50': float(np.percentile(a, 50)), 'p99': float(np.percentile(a, 99)),
                          'min': float(a.min()), 'max': float(a.max())} if a.size else None)
        out['stage_ms'] = {t: float(np.percentile(np.array(list(v.values())) * 1e3, 50))
                           for t, v in stage_lat.items() if v}
        if cfg.get('stages'):
            out['segments'] = latency_segments(stage_lat['measurements'],
                                               stage_lat['features'], lat_by_frame)
    except Exception as exc:  # noqa: BLE001 - reported in the table
        out['error'] = f'{type(exc).__name__}: {exc}'
    finally:
        procs.stop_all()
        node.destroy_node()
        rclpy.try_shutdown()
    return out


def run_floor(cfg: dict) -> dict:
    """Child process: the row's floors (:mod:`floor`), with the nodes' environment."""
    tmp = Path(cfg['tmp'])
    scen = tmp / f'scenario_{cfg["name"]}_floor.yaml'
    write_scenario(scen, cfg['width'], cfg['height'], cfg['mode'], cfg['rate_hz'])
    out = {}
    try:
        rate = cfg['rate_hz'] if cfg['mode'] == 'realtime' else 100.0
        # realtime: the work as the nodes pay it, each node's parts once a frame after an
        # idle gap (the frame period, at most PACE_MAX_S: the cost is the same from 1 to
        # 33 ms); lockstep keeps the nodes busy: the back-to-back work (the lower one)
        gap = min(1.0 / rate, PACE_MAX_S) if cfg['mode'] == 'realtime' else 0.0
        out['work'] = floor_mod.measure_work(scen, calls=cfg.get('floor_calls', 100), gap=gap)
        if cfg.get('compose'):
            # the composed loop's hops stay in its process but the last one: the twist
            # leaves it for the monitor (another process), as in the separate loop
            hops = floor_mod.measure_hops_in_process(cfg['width'], cfg['height'], rate,
                                                     samples=cfg.get('floor_samples', 150))
            out_hops = floor_mod.measure_hops(cfg['width'], cfg['height'], rate,
                                              samples=cfg.get('floor_samples', 150),
                                              env=os.environ.copy())
            hops['twist'] = out_hops['twist']
        else:
            hops = floor_mod.measure_hops(cfg['width'], cfg['height'], rate,
                                          samples=cfg.get('floor_samples', 150),
                                          env=os.environ.copy())
        out['hops_ms'] = {t: ({'p50': float(np.median(hops[t])) * 1e3,
                               'p99': float(np.percentile(hops[t], 99)) * 1e3,
                               'n': int(hops[t].size)} if hops[t].size else None)
                          for t in floor_mod.HOP_TOPICS}
        if cfg.get('compose'):
            out['cpu_hop'] = hops['cpu_hop']
        else:
            out['cpu_receive'], out['cpu_send'] = hops['cpu_receive'], hops['cpu_send']
        out['floor_b2b_ms'] = floor_mod.latency_floor(hops, out['work']['stages']) * 1e3
        out['floor_ms'] = (floor_mod.latency_floor(hops, out['work']['paced']['stages']) * 1e3
                           if 'paced' in out['work'] else out['floor_b2b_ms'])
        # the same parts with their own spread: what p99 a loop paying only them would have
        w = out['work'].get('paced') or out['work']
        out['floor_spread_ms'] = {k: v * 1e3 for k, v in floor_mod.latency_floor_spread(
            hops, w['stage_samples']).items()}
    except Exception as exc:  # noqa: BLE001 - reported in the table
        out['error'] = f'{type(exc).__name__}: {exc}'
    return out


def fmt_floor(r: dict, fl: dict) -> list[str]:
    """Return the floor lines of a row: latency / floor, CPU per frame per node."""
    if 'error' in fl:
        return [f'    floor: ERROR {fl["error"]}']
    h = fl['hops_ms']
    paced = fl['work'].get('paced') or fl['work']     # lockstep: the back-to-back work
    st, b2b = paced['stages'], fl['work']['stages']
    hop = ' '.join(f'{t[:5]} {v["p50"]:.2f}' if v else f'{t[:5]} -' for t, v in h.items())
    lines = [f'    floor {fl["floor_ms"]:6.2f} ms = hops p50 ({hop}) + work (extract '
             f'{st["extraction"] * 1e3:.2f} features {st["features"] * 1e3:.3f} control '
             f'{st["control"] * 1e3:.3f}) ms; render {st["render"] * 1e3:.2f} ms (not in the '
             f'latency)']
    if 'gap' in paced:
        lines.append(f'    (work once a frame after {paced["gap"] * 1e3:.0f} ms idle, as the '
                     f'nodes run it; back to back: extract {b2b["extraction"] * 1e3:.2f} '
                     f'features {b2b["features"] * 1e3:.3f} control {b2b["control"] * 1e3:.3f} '
                     f'ms, floor {fl["floor_b2b_ms"]:.2f} ms)')
    else:
        lines.append('    (work back to back: the lockstep nodes hardly idle)')
    lat = r.get('lat_ms')
    if lat and fl['floor_ms'] > 0:
        vs_b2b = (f'; against the back-to-back floor p50 {lat["p50"] / fl["floor_b2b_ms"]:.2f}x '
                  f'p99 {lat["p99"] / fl["floor_b2b_ms"]:.2f}x' if 'gap' in paced else '')
        lines.append(f'    latency / floor: p50 {lat["p50"] / fl["floor_ms"]:.2f}x  '
                     f'p99 {lat["p99"] / fl["floor_ms"]:.2f}x  (target p99 <= 1.5x{vs_b2b})')
        sp = fl.get('floor_spread_ms')
        if sp and sp['p99'] > 0:
            lines.append(f"    the floor with its parts' own spread (their samples summed as "
                         f'independent draws): p50 {sp["p50"]:.2f} p99 {sp["p99"]:.2f} ms = '
                         f'{sp["p99"] / fl["floor_ms"]:.2f}x the floor; latency p99 / this '
                         f'p99 {lat["p99"] / sp["p99"]:.2f}x')
    fr = r.get('frames', 0)
    if fr and 'cpu_s' in r and r.get('compose'):
        # one process: its CPU per frame against the four nodes' work+ser, and + the
        # in-process transport of every message the loop sends (one send + one take each)
        nodes = paced['nodes']
        b = sum(sum(v.values()) for v in nodes.values()) * 1e3
        hop = fl.get('cpu_hop', float('nan'))
        n_msgs = sum(n_out for _n_in, n_out in floor_mod.MESSAGES_PER_FRAME.values())
        bt = b + n_msgs * hop * 1e3
        c = r['cpu_s']['compose'] / fr * 1e3
        lines.append(f'    CPU per frame: comp {c:5.2f} ms = {c / b:4.1f}x work+ser {b:5.2f} '
                     f'(the four nodes), {c / bt:4.1f}x +transport {bt:5.2f} ({n_msgs} '
                     f'in-process messages of {hop * 1e3:.3f} ms of CPU each, send + take)')
    elif fr and 'cpu_s' in r:
        parts = []
        rx, tx = fl.get('cpu_receive', float('nan')), fl.get('cpu_send', float('nan'))
        for n, budget in paced['nodes'].items():
            b = sum(budget.values()) * 1e3
            n_in, n_out = floor_mod.MESSAGES_PER_FRAME[n]
            bt = b + (n_in * rx + n_out * tx) * 1e3
            c = r['cpu_s'][n] / fr * 1e3
            parts.append(f'{n[:4]} {c:5.2f} ms = {c / b:4.1f}x work+ser {b:5.2f}, '
                         f'{c / bt:4.1f}x +transport {bt:5.2f}')
        lines.append('    CPU per frame: ' + ' | '.join(parts))
        lines.append(f'    (transport per message, this run: receive {rx * 1e3:.3f} ms, send '
                     f'{tx * 1e3:.3f} ms of CPU; target CPU <= 1.5x work+ser)')
    return lines


# ------------------------------------------------------------------ the table
COMPARE = (('single', 'default'), ('events', 'default'), ('events', 'shm'))


def compare_configurations() -> list[dict]:
    """Each configuration with every (executor, profile) of :data:`COMPARE`, adjacent."""
    rows = []
    for w, h, mode, rate in ((640, 480, 'realtime', 30), (640, 480, 'realtime', 100),
                             (640, 480, 'lockstep', 10),
                             (1280, 720, 'realtime', 30), (1280, 720, 'lockstep', 5)):
        for ex, prof in COMPARE:
            rows.append({'width': w, 'height': h, 'mode': mode, 'rate_hz': rate,
                         'profile': prof, 'executor': ex})
    for i, r in enumerate(rows):
        r['name'] = (f'{i:02d}_{r["width"]}x{r["height"]}_{r["mode"]}_{r["rate_hz"]:g}_'
                     f'{r["executor"]}_{r["profile"]}')
    return rows


def configurations(quick: bool) -> list[dict]:
    """Image size × mode × rate × DDS profile rows."""
    rows = []
    vga_rates = (30, 100) if quick else (30, 100, 200, 300)
    for r in vga_rates:
        rows.append({'width': 640, 'height': 480, 'mode': 'realtime', 'rate_hz': r,
                     'profile': 'default'})
    for prof in ('default',) if quick else ('default', 'shm'):
        rows.append({'width': 640, 'height': 480, 'mode': 'lockstep', 'rate_hz': 10,
                     'profile': prof})
    for prof in () if quick else ('default', 'shm'):
        rows.append({'width': 1280, 'height': 720, 'mode': 'realtime', 'rate_hz': 30,
                     'profile': prof})
        rows.append({'width': 1280, 'height': 720, 'mode': 'lockstep', 'rate_hz': 5,
                     'profile': prof})
    # the same VGA rows with the four nodes composed in one process (vs_ros.nodes.compose)
    rows += [dict(r, compose=True) for r in rows
             if r['width'] == 640 and r['profile'] == 'default']
    for i, r in enumerate(rows):
        r['name'] = (f'{i:02d}_{r["width"]}x{r["height"]}_{r["mode"]}_{r["rate_hz"]:g}_'
                     f'{r["profile"]}' + ('_compose' if r.get('compose') else ''))
    return rows


def fmt_row(r: dict) -> str:
    """One result line."""
    head = (f'{r["width"]}x{r["height"]} {r["mode"]:8s} '
            f'{(str(r["rate_hz"]) + " Hz") if r["mode"] == "realtime" else "max":7s} '
            f'{r.get("executor", "events"):6s} {r["profile"]:7s}'
            f'{" composed" if r.get("compose") else ""}')
    if 'error' in r:
        return f'{head} ERROR {r["error"]}'
    fr, cm, w = r['frames'], r['cmds'], r['wall']
    drop = 100.0 * (1.0 - cm / fr) if fr else float('nan')
    lat = r['lat_ms']
    lat_s = (f'p50 {lat["p50"]:6.2f} p99 {lat["p99"]:7.2f} min {lat["min"]:5.2f} '
             f'max {lat["max"]:7.2f} ms' if lat else 'no latency samples')
    cpu = ' '.join(f'{n[:4]} {v:4.0f}%' for n, v in r['cpu_pct'].items())
    rss = ' '.join(f'{n[:4]} {v:4.0f}' for n, v in r['rss_mb'].items())
    st = ''.join(f' | p50 stamp→{t} {v:5.2f} ms' for t, v in r.get('stage_ms', {}).items())
    gaps = (f' ({r["stamp_gaps"]} frame periods without a frame)'
            if r.get('stamp_gaps') else '')
    seg = r.get('segments')
    if seg:
        st += (f'\n    segments (ms; p50 / p99 / mean of the worst {seg["n_worst"]} of '
               f'{seg["n"]} frames against all frames\' mean): ' + ', '.join(
                   f'{name} {seg[name]["p50"]:.2f} / {seg[name]["p99"]:.2f} / '
                   f'{seg[name]["worst_mean"]:.2f} vs {seg[name]["mean"]:.2f}'
                   for name in SEGMENTS))
    return (f'{head} frames {fr / w:6.1f}/s{gaps} cmds {cm / w:6.1f}/s drop {drop:5.1f}% | '
            f'{lat_s} | CPU {cpu} | RSS MB {rss}{st}')


def main(argv=None) -> int:
    """Run every configuration in its own child process and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=8.0, help='measurement window per row')
    ap.add_argument('--quick', action='store_true', help='fewer realtime rates')
    ap.add_argument('--only', default='', help='run rows whose name contains this')
    ap.add_argument('--compare', action='store_true',
                    help='each configuration with every variant of COMPARE, interleaved')
    ap.add_argument('--stages', action='store_true',
                    help='also take the measurements and features topics: the latency by '
                    'segment, and where its tail accrues')
    ap.add_argument('--no-floor', action='store_true', help='skip the floors (faster)')
    ap.add_argument('--one', help=argparse.SUPPRESS)
    ap.add_argument('--floor', help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.one:
        print(json.dumps(run_one(json.loads(a.one))))
        return 0
    if a.floor:
        print(json.dumps(run_floor(json.loads(a.floor))))
        return 0
    print(machine_info())
    tmp = Path(tempfile.mkdtemp(prefix='vs_ros_bench_e2e_'))
    print(f'window {a.seconds:g} s per row after the first command + 1 s; logs in {tmp}')
    rows = [r for r in (compare_configurations() if a.compare else configurations(a.quick))
            if a.only in r['name']]
    for cfg in rows:
        cfg.update(tmp=str(tmp), seconds=a.seconds, startup_timeout=60.0, stages=a.stages)
        env = os.environ.copy()
        for var in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE',
                    'VS_ROS_FASTDDS_PROFILE', 'VS_ROS_EXECUTOR'):
            env.pop(var, None)
        if cfg['profile'] != 'shm':     # 'shm': the launcher sets the shipped profile
            env['VS_ROS_FASTDDS_PROFILE'] = '0'
        env['VS_ROS_EXECUTOR'] = cfg.get('executor', 'events')
        fl = None
        if not a.no_floor:
            from vs_ros.launcher import child_environment
            q = subprocess.run([sys.executable, __file__, '--floor', json.dumps(cfg)],
                               env=child_environment(env), capture_output=True, text=True,
                               timeout=240)
            try:
                fl = json.loads(q.stdout.strip().splitlines()[-1])
            except (IndexError, json.JSONDecodeError):
                fl = {'error': f'floor child failed rc={q.returncode}: {q.stderr[-300:]}'}
        p = subprocess.run([sys.executable, __file__, '--one', json.dumps(cfg)], env=env,
                           capture_output=True, text=True, timeout=a.seconds + 120)
        try:
            res = json.loads(p.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            res = dict(cfg, error=f'child failed rc={p.returncode}: {p.stderr[-300:]}')
        print(fmt_row(res), flush=True)
        if fl is not None and 'error' not in res:
            print('\n'.join(fmt_floor(res, fl)), flush=True)
    print(f'load average after the run: {os.getloadavg()}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
