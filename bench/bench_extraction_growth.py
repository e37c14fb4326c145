"""
How extraction cost grows with the image: dots, sphere and tags at 640×480 … 3840×2160.

Run: ``python bench/bench_extraction_growth.py [--quick]`` (about a minute; ``--quick`` ~20 s).

At each resolution (the scene scaled with the image: same field of view, dots and
sphere and tag covering the same fraction of the frame, σ = 2 grey levels of noise):

* **dots**: :func:`vs_ros.core.vision.dots.detect_dots` on 4 dots (r = 6 px at VGA);
* **sphere**: :func:`vs_ros.core.vision.blobs.measure_blob` on a sphere of 6 cm at 0.6 m;
* **tags**: :class:`vs_ros.core.vision.tags.TagDetector` (``apriltag_36h11``, edge
  refinement) on one tag a fifth of the image wide (skipped, with the reason, if the
  module or OpenCV's aruco is missing);
* **floor**: one OpenCV pass over the same image (``cv2.threshold``, 8-bit, in place
  of nothing): what touching every pixel once costs on this machine now.

Printed: ms per frame (median), ns per pixel, and the ratio to the floor at that
resolution, with the machine line first.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

from machine import floor_line, machine_info, numpy_floor, time_calls  # noqa: E402, I100

from vs_ros.core.cameras.perspective import PerspectiveCamera  # noqa: E402
from vs_ros.core.vision.blobs import measure_blob  # noqa: E402
from vs_ros.core.vision.dots import detect_dots  # noqa: E402
from vs_ros.core.vision.synthetic import add_noise, dots_image, draw_sphere, quantize  # noqa: E402

RESOLUTIONS = ((640, 480), (1280, 720), (1920, 1080), (3840, 2160))


def four_dots(w: int, h: int) -> np.ndarray:
    """Corners of a centred quadrilateral (u, v)."""
    c = np.array([w / 2, h / 2])
    return c + np.array([[-0.25 * w, -0.25 * h], [0.22 * w, -0.2 * h],
                         [0.2 * w, 0.25 * h], [-0.2 * w, 0.22 * h]])


def tag_image(w: int, h: int):
    """One apriltag_36h11 tag (id 3) a fifth of the image wide, grey 30/220, noisy; or None."""
    try:
        from vs_ros.core.vision.tags import tag_bitmap, TagDetector
    except ImportError as exc:
        return None, f'vs_ros.core.vision.tags not available ({exc})'
    bits = tag_bitmap('apriltag_36h11', 3, margin=1)
    side = int(round(w / 5))
    tag = cv2.resize(bits.astype(np.uint8), (side, side), interpolation=cv2.INTER_NEAREST)
    img = np.full((h, w), 220.0)
    y0, x0 = (h - side) // 2, (w - side) // 2
    img[y0:y0 + side, x0:x0 + side] = np.where(tag > 0, 220.0, 30.0)
    img = quantize(add_noise(cv2.GaussianBlur(img, (0, 0), 0.7), 2.0, 3))
    det = TagDetector('apriltag_36h11', ids=(3,))
    found = det.detect(img)
    if not found:
        return None, 'the tag was not detected in the synthetic image'
    return (det, img), ''


def main(argv=None) -> int:
    """Print the machine, the floor and ms per frame per extractor and resolution."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--repeats', type=int, default=40)
    ap.add_argument('--quick', action='store_true', help='15 repeats')
    a = ap.parse_args(argv)
    if a.quick:
        a.repeats = 15
    print(machine_info([f'opencv threads {cv2.getNumThreads()}']))
    print(floor_line(numpy_floor()))
    print(f'ms per frame, median of {a.repeats}; floor = one cv2.threshold pass over the image')
    rows = {}
    for (w, h) in RESOLUTIONS:
        scale = w / 640.0
        cam = PerspectiveCamera.from_focal(0.8 * w, w, h)
        dots = dots_image(four_dots(w, h), 6.0 * scale, w, h, background=20, level=220,
                          noise_sigma=2.0)
        img = np.full((h, w), 20.0)
        draw_sphere(img, cam, [0.05, -0.03, 0.6], 0.06, 160.0)
        sphere = quantize(add_noise(img, 2.0, 1))
        buf = np.empty_like(dots)
        cands = {'floor': lambda: cv2.threshold(dots, 100, 255, cv2.THRESH_BINARY, dst=buf),
                 'dots': lambda: detect_dots(dots),
                 'sphere': lambda: measure_blob(sphere, cam)}
        tags, why = tag_image(w, h)
        if tags is not None:
            det, timg = tags
            cands['tags'] = lambda: det.detect(timg)
        med = {}
        for name, fn in cands.items():
            fn()
            med[name] = float(np.median(time_calls(fn, a.repeats))) * 1e3
        rows[(w, h)] = med
        px = w * h
        line = '  '.join(f'{k} {v:8.3f} ms ({v * 1e6 / px:5.1f} ns/px, '
                         f'{v / med["floor"]:5.1f}x floor)'
                         for k, v in med.items() if k != 'floor')
        print(f'{w}x{h:<5d} floor {med["floor"]:7.3f} ms | {line}'
              + ('' if tags is not None else f'  tags skipped: {why}'))
    # growth: ms per megapixel between the smallest and the largest image
    (w0, h0), (w1, h1) = RESOLUTIONS[0], RESOLUTIONS[-1]
    dpx = (w1 * h1 - w0 * h0) / 1e6
    for k in rows[(w0, h0)]:
        if k in rows[(w1, h1)]:
            print(f'{k:7s}: {(rows[(w1, h1)][k] - rows[(w0, h0)][k]) / dpx:6.3f} ms per extra '
                  f'megapixel ({rows[(w1, h1)][k] / rows[(w0, h0)][k]:5.1f}x from 640x480 to '
                  f'{w1}x{h1}, {w1 * h1 / (w0 * h0):.0f}x the pixels)')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
