"""
Benchmark of the dots stage on real footage (issue 30): ms per VGA frame, beside its floor.

Run: ``python bench/bench_dots_real.py`` (about a minute; ``--frames 10`` for a
check that it runs).  The frames are the kept real frames of
``test/data/dots`` (or the full clips with ``VS_ROS_VISP_IMAGES``), scaled to
640×480 (the Must-show's VGA), and a seeded clutter sequence rendered at VGA
(:mod:`vs_ros.core.sim.clutter`).  Per clip it prints the time of
:meth:`ExtractionStage.process` while tracking (the target acquired) and of an
acquisition frame (the stage reset before each), with the ratio to the floor.

The floor, measured in the same run: the one full-frame pass the local
detector cannot avoid at acquisition (``cv2.adaptiveThreshold`` of a VGA
frame: a box mean and a compare), and numpy's smallest call
(:func:`bench.machine.numpy_floor`).  Run it on an idle machine (the load is
printed first).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import sys

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

# the node processes' thread limits, before numpy and cv2 load
import vs_ros.nodes  # noqa: E402, F401, I100, I202

import cv2  # noqa: E402, I100
from machine import floor_line, machine_info, numpy_floor, stats, time_calls  # noqa: E402, I100
import numpy as np  # noqa: E402

from vs_ros.core.kinds.points.extraction import ExtractionStage  # noqa: E402
from vs_ros.core.sim.clutter import clutter_sequence, LAYOUTS  # noqa: E402
from vs_ros.core.vision.assignment import warm_up  # noqa: E402

DATA = ROOT / 'test' / 'data' / 'dots'
VGA = (640, 480)
SQUARE = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float) * 50 + 200
RING12 = np.array([[i, 0] for i in range(4)] + [[3, i] for i in range(1, 4)]
                  + [[i, 3] for i in (2, 1, 0)] + [[0, i] for i in (2, 1)], float) * 30 + 100


def _real(clip: str, n: int) -> list:
    """Frames of a real clip scaled to VGA (the full clip with ``VS_ROS_VISP_IMAGES``)."""
    d = os.environ.get('VS_ROS_VISP_IMAGES')
    files = (sorted((Path(d) / clip).glob('image.*.pgm')) if d
             else sorted((DATA / clip).glob('image.*.png')))
    frames = [cv2.imread(str(f), cv2.IMREAD_GRAYSCALE) for f in files[:n]]
    return [cv2.resize(f, VGA, interpolation=cv2.INTER_LINEAR) for f in frames]


def _time_tracking(layout, frames, repeats: int) -> np.ndarray:
    """Per-frame time of process() over the sequence, the target acquired at its first frame."""
    out = []
    for _ in range(repeats):
        stage = ExtractionStage(len(layout), layout)
        stage.process(frames[0])
        it = iter(frames[1:])
        out.append(time_calls(lambda: stage.process(next(it)), len(frames) - 1))
    return np.concatenate(out)


def _time_acquisition(layout, frames, n: int) -> np.ndarray:
    stage = ExtractionStage(len(layout), layout)
    k = [0]

    def one():
        stage.reset()
        stage.process(frames[k[0] % len(frames)])
        k[0] += 1
    return time_calls(one, n)


def main(argv=None) -> int:
    """Print the figures (see the module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--frames', type=int, default=50, help='frames per clip (default 50)')
    ap.add_argument('--repeats', type=int, default=3, help='passes over each clip')
    a = ap.parse_args(argv)
    print(machine_info())
    warm_up()                   # SciPy's import is not a frame's cost (the node does this too)
    vga = np.random.default_rng(0).integers(0, 255, (VGA[1], VGA[0]), dtype=np.uint8)
    block = (max(VGA) // 8) | 1
    thr = np.median(time_calls(lambda: cv2.adaptiveThreshold(
        vga, 255, cv2.ADAPTIVE_THRESH_MEAN_C, cv2.THRESH_BINARY, block, -20.0), 200)) * 1e3
    floor = numpy_floor()
    print(floor_line(floor) + f' | VGA adaptive threshold {thr:.3f} ms')
    syn = [f.image for f in clutter_sequence(3, a.frames, 'square', step_px=6.0)]
    clips = [('mire-2 (real, 4 dots, VGA)', SQUARE, _real('mire-2', a.frames)),
             ('cube (real, 12 dots, VGA)', RING12, _real('cube', a.frames)),
             ('clutter render (4 dots, VGA)', LAYOUTS['square'] * 100 + [320, 240], syn)]
    print(f'{"clip":32s} {"mode":12s} ms per frame')
    for name, layout, frames in clips:
        if len(frames) < 2:
            print(f'{name:32s} (no frames)')
            continue
        t = _time_tracking(layout, frames, a.repeats)
        print(f'{name:32s} {"tracking":12s} {stats(t, "ms", 1e3)}  '
              f'= {np.median(t) * 1e3 / thr:.1f} x floor')
        t = _time_acquisition(layout, frames, min(len(frames), 20))
        print(f'{name:32s} {"acquisition":12s} {stats(t, "ms", 1e3)}  '
              f'= {np.median(t) * 1e3 / thr:.1f} x floor')
    return 0


if __name__ == '__main__':
    sys.exit(main())
