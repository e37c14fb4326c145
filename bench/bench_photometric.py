"""
Photometric servoing's cost per frame and its four-node loop at 320×240 (issue 33).

Two parts, each printed beside its floor:

* **core work** (this process, the nodes' thread limits): per frame, the
  render of ``config/photometric.yaml`` (Klimt, 320×240), the photometric
  extraction (66 000 pixels → the 29-number reduced system) for the desired,
  current and mean matrices, the family's Levenberg–Marquardt step and the
  control step; beside it ``bench/floor.py``'s ``measure_work`` of the same
  scenario (render, extraction, features, control, the message conversions and
  (de)serialisations as the nodes do them).  The measurements message is
  29 doubles; the full system (``s`` and ``L``, 66 000 × 7 float64) would be
  3.7 MB a frame.
* **the loop** (``--loop``, inside the network namespace: ``bash scripts/netns.sh
  .venv/bin/python bench/bench_photometric.py --loop``): the four node processes
  in realtime mode at ``--rate`` (30 Hz) for ``--seconds``, frames per second and
  drops (``bench_e2e.run_one``, its monitor and definitions), with the
  scenario's floor beside it.

Run on an idle machine (``uptime`` < 0.6); ``--quick`` for a smoke run.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

import vs_ros.nodes  # noqa: E402, F401, I100, I202 - the nodes' thread limits first

import yaml  # noqa: E402, I100

import floor as floor_mod  # noqa: E402, I100
from machine import machine_info  # noqa: E402

CONFIG = ROOT / 'config' / 'photometric.yaml'


def _median_ms(fn, n: int) -> float:
    fn()
    t = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(t)


def core_work(n: int) -> dict:
    """Median ms of each per-frame part (module docstring)."""
    from vs_ros.core.loop.scenario import build_stages
    from vs_ros.core.scenarios.schema import load_scenario
    params = load_scenario(CONFIG)
    sim, ex, feats, servo = build_stages(params)
    img = sim.render()
    out = {'render': _median_ms(sim.render, n)}
    for law in ('desired', 'current', 'mean'):
        ex.law = law
        out[f'extract_{law}'] = _median_ms(lambda: ex.process(img), n)
    ex.law = 'desired'
    meas = ex.process(img)
    out['features_step'] = _median_ms(lambda: feats.compute(meas, sim.camera_estimate), n)
    sample = feats.compute(meas, sim.camera_estimate)
    out['control_step'] = _median_ms(lambda: servo.step(sample), n)
    out['pixels'] = ex.feature.size
    return out


def run_loop(seconds: float, rate: float) -> dict:
    """Run the four nodes in realtime mode under bench_e2e's monitor; return its figures."""
    import bench_e2e

    def write(path, width, height, mode, rate_hz):
        doc = yaml.safe_load(CONFIG.read_text())
        sp = doc['sim_robot']['ros__parameters']
        # the servoing phase's throughput: no idle heartbeat once it converges (the window
        # can reach the convergence, ~8 s after the first command); bench_idle measures idling
        sp.update({'mode': mode, 'rate_hz': float(rate_hz), 'idle_rate_hz': 0.0})
        doc['/**']['ros__parameters']['target.texture'] = str(
            ROOT / 'test' / 'data' / 'textures' / 'Klimt.pgm')
        path.write_text(yaml.safe_dump(doc, sort_keys=False))
    bench_e2e.write_scenario = write
    with tempfile.TemporaryDirectory() as tmp:
        cfg = {'name': 'photometric', 'tmp': tmp, 'width': 320, 'height': 240,
               'mode': 'realtime', 'rate_hz': rate, 'seconds': seconds,
               'startup_timeout': 60.0}
        return bench_e2e.run_one(cfg)


def main(argv=None) -> int:
    """Print the core work with its floor; with ``--loop``, the loop's rate and drops."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--calls', type=int, default=60)
    ap.add_argument('--seconds', type=float, default=8.0)
    ap.add_argument('--rate', type=float, default=30.0)
    ap.add_argument('--loop', action='store_true', help='also run the four-node loop')
    ap.add_argument('--quick', action='store_true', help='a smoke run (few calls, 2 s)')
    ap.add_argument('--one', action='store_true', help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.quick:
        a.calls, a.seconds = 5, 2.0
    if a.one:
        print(json.dumps(run_loop(a.seconds, a.rate)))
        return 0
    print(machine_info() if callable(machine_info) else '')
    w = core_work(a.calls)
    print(f'core work per frame (median of {a.calls}, {w["pixels"]} pixels):')
    for k, v in w.items():
        if k != 'pixels':
            print(f'  {k:28s} {v:8.3f} ms')
    fl = floor_mod.measure_work(CONFIG, calls=a.calls)
    print('floor (bench/floor.py measure_work, same scenario, s):')
    for k, v in fl['stages'].items():
        print(f'  {k:28s} {1e3 * v:8.3f} ms')
    budget = 1e3 / a.rate
    total = w['render'] + w['extract_desired'] + w['features_step'] + w['control_step']
    print(f'sum of the four stages {total:.2f} ms = {total / budget:.2f} of a {a.rate:g} Hz '
          'frame period')
    if not a.loop:
        return 0
    if os.environ.get('VS_ROS_IN_NETNS') != '1':
        print('--loop needs the network namespace: bash scripts/netns.sh .venv/bin/python '
              'bench/bench_photometric.py --loop')
        return 2
    q = subprocess.run([sys.executable, __file__, '--one', '--seconds', str(a.seconds),
                        '--rate', str(a.rate)], capture_output=True, text=True,
                       env=dict(os.environ), timeout=a.seconds + 180)
    try:
        r = json.loads(q.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        print('loop run failed:', q.stderr[-2000:])
        return 1
    if 'error' in r:
        print('loop run failed:', r['error'])
        return 1
    expected = a.rate * r['wall']
    drops = 100.0 * (1.0 - r['cmds'] / max(r['frames'], 1))
    print(f"loop at {a.rate:g} Hz, 320x240: {r['frames'] / r['wall']:.1f} frames/s "
          f"(expected {expected / r['wall']:.1f}), {r['cmds']} commands for {r['frames']} "
          f"frames: {drops:.1f} % drops, stamp gaps {r['stamp_gaps']}, latency "
          f"{r['lat_ms']}")
    print('CPU % per node:', {k: round(v, 1) for k, v in r['cpu_pct'].items()})
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
