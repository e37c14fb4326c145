"""
Benchmark of ``vs-ros extract`` on a sequence: ms per frame, split, beside its floors.

Run: ``python bench/bench_extract_sequence.py [INPUT] [--points N] [--frames A:B]``
(default: 60 simulator renders of the four-dot scenario at 640×480 under a
hand-held-like motion, written as PNG files in a temporary folder; INPUT is
any folder, glob, numbered pattern or video ``vs-ros extract`` takes, e.g.
``test/data/video/cube.mpeg --points 12``).

Per frame, in this run and on these frames: **read** (decode + grey, what
any reader of the recording pays: the floor of the whole), **track** (the
kind's extraction stage, :class:`~vs_ros.core.stages.sequence.SequenceExtraction`,
the ``feature_extractor`` node's stage), **record** (the JSON Lines object and
its text).  The first frame (acquisition, and the solver's first call) is
reported apart.  Beside them two floors measured in the same run on the same
frames: one fixed-level ``cv2.threshold`` of the whole frame (one pass over
its pixels: the least a full-frame detector does) and the numpy call floor
(:func:`machine.numpy_floor`).  Judge the tracking by its ratio to the
threshold floor, not by its milliseconds: machines differ 1.5–3×.  Run it on
an idle machine (``uptime`` load < 0.6) for figures to keep.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from machine import floor_line, machine_info, numpy_floor, stats  # noqa: E402, I100
from vs_ros.core.scenarios.schema import load_scenario  # noqa: E402
from vs_ros.core.stages.sequence import (extraction_values, frame_record,  # noqa: E402
                                         SequenceExtraction)
from vs_ros.core.stages.simulation import SimulationStage  # noqa: E402
from vs_ros.core.vision.frame_source import FrameSource  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
TWIST = np.array([0.04, -0.03, 0.05, 0.02, -0.03, 0.15])


def sim_frames(folder: str, n: int) -> str:
    """Write ``n`` renders of the four-dot scenario as PNG files; return the folder."""
    sim = SimulationStage.from_params(load_scenario(
        os.path.join(ROOT, 'config', 'four_points_45deg.yaml'))['sim_robot'])
    for i in range(n):
        cv2.imwrite(os.path.join(folder, f'frame{i:04d}.png'), sim.render())
        sim.step(TWIST, 0.05)
    return folder


def run(source: str, points: int, frames: tuple[int, int | None]) -> dict:
    """Time read / track / record per frame, and the threshold floor on the same frames."""
    src = FrameSource(source)
    if frames != (0, None):
        src.select(*frames)
    seq = SequenceExtraction(extraction_values(points=points))
    t = {'read': [], 'track': [], 'record': [], 'threshold floor': []}
    found = slots = 0
    clock = time.perf_counter
    while True:
        t0 = clock()
        f = src.read()
        if f is None:
            break
        gray = f.gray
        t1 = clock()
        meas = seq.process(gray)
        t2 = clock()
        rec = frame_record(f.index, f.name, meas)
        json.dumps(rec)
        t3 = clock()
        cv2.threshold(gray, 128, 255, cv2.THRESH_BINARY)
        t4 = clock()
        for k, dt in zip(t, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
            t[k].append(dt)
        found += rec.get('found', 0)
        slots += len(rec.get('points', ()))
    src.close()
    return {'times': t, 'found': found, 'slots': slots, 'size': src.shape}


def main(argv=None) -> int:
    """Print the machine, the floors and the per-frame figures."""
    ap = argparse.ArgumentParser(description=__doc__.strip().split('\n')[0])
    ap.add_argument('input', nargs='?', default=None, help='default: 60 VGA sim renders')
    ap.add_argument('--points', type=int, default=4)
    ap.add_argument('--frames', default='', help='START:STOP of the recording')
    ap.add_argument('--renders', type=int, default=60, help='sim frames when no INPUT (60)')
    a = ap.parse_args(argv)
    a0, _, b0 = a.frames.partition(':')
    frames = (int(a0) if a0 else 0, int(b0) if b0 else None)
    print(machine_info())
    print(floor_line(numpy_floor()))
    with tempfile.TemporaryDirectory() as tmp:
        source = a.input or sim_frames(tmp, a.renders)
        res = run(source, a.points, frames)
    t = res['times']
    first = {k: v.pop(0) for k, v in t.items()}
    n = len(t['read']) + 1
    h, w = res['size'][:2]
    print(f'{a.input or "sim renders"}: {n} frames {w}x{h}, --points {a.points}: '
          f'{res["found"]} of {res["slots"]} point-frames found')
    print(f'  first frame: read {first["read"] * 1e3:.2f} ms, track {first["track"] * 1e3:.2f} ms'
          ' (acquisition)')
    if not t['read']:
        return 0
    floor = float(np.median(t['threshold floor']))
    for k, v in t.items():
        ratio = np.median(v) / floor if floor > 0 else float('nan')
        print(f'  {k:16s} {stats(v, "ms", 1e3)}   {ratio:6.2f}x threshold floor')
    total = np.asarray(t['read']) + np.asarray(t['track']) + np.asarray(t['record'])
    print(f'  {"whole frame":16s} {stats(total, "ms", 1e3)}   '
          f'{np.median(total) / floor:6.2f}x threshold floor')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
