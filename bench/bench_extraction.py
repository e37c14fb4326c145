"""Benchmark of image feature extraction: ms per frame and centroid accuracy.

Run: ``python bench/bench_extraction.py`` (a minute or two).  Images come from
:mod:`vs_ros.core.vision.synthetic` (area-sampled, exact ground truth).
"""

from __future__ import annotations

import os
import platform
import sys
import time

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))

from vs_ros.core.cameras.perspective import PerspectiveCamera  # noqa: E402
from vs_ros.core.vision.blobs import measure_blob  # noqa: E402
from vs_ros.core.vision.dots import detect_dots  # noqa: E402
from vs_ros.core.vision.marks import detect_marks  # noqa: E402
from vs_ros.core.vision.synthetic import (add_noise, draw_disc, draw_sphere,  # noqa: E402
                                          dots_image, quantize)


def machine_info() -> str:
    """Return a one-paragraph description of the machine and library versions."""
    cpu = platform.processor() or platform.machine()
    try:
        with open('/proc/cpuinfo') as f:
            for line in f:
                if line.startswith('model name'):
                    cpu = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    return (f'platform {platform.platform()} | python {platform.python_version()} | CPU {cpu} '
            f'x{os.cpu_count()} | numpy {np.__version__} | opencv {cv2.__version__} '
            f'(threads {cv2.getNumThreads()})')


def timing(fn, repeats: int) -> str:
    """Run ``fn`` ``repeats`` times; return 'median p99 min max' in ms."""
    fn()
    ts = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts[i] = time.perf_counter() - t0
    ts *= 1e3
    return (f'median {np.median(ts):7.3f}  p99 {np.percentile(ts, 99):7.3f}  '
            f'min {ts.min():7.3f}  max {ts.max():7.3f} ms')


def four_dots(w: int, h: int) -> np.ndarray:
    """Corners of a centred quadrilateral (u, v)."""
    c = np.array([w / 2, h / 2])
    return c + np.array([[-0.25 * w, -0.25 * h], [0.22 * w, -0.2 * h],
                         [0.2 * w, 0.25 * h], [-0.2 * w, 0.22 * h]])


def main(repeats: int = 300) -> None:
    """Print machine info, timings and accuracy."""
    print(machine_info())
    for (w, h) in [(640, 480), (1280, 720)]:
        f = 0.8 * w
        cam = PerspectiveCamera.from_focal(f, w, h)
        dots = dots_image(four_dots(w, h), 6.0 * w / 640, w, h, background=20, level=220,
                          noise_sigma=2.0)
        img = np.full((h, w), 20.0)
        draw_sphere(img, cam, [0.05, -0.03, 0.6], 0.06, 160.0)
        sphere = quantize(add_noise(img, 2.0, 1))
        uv0 = cam.project(np.array([0.05, -0.03, 0.6 - 0.06]))
        draw_disc(img, uv0 + [-15 * w / 640, -10 * w / 640], 4.0 * w / 640, 255.0)
        draw_disc(img, uv0 + [18 * w / 640, 5 * w / 640], 4.0 * w / 640, 255.0)
        cc = quantize(add_noise(img, 2.0, 2))
        print(f'--- {w}x{h} (noise sigma 2) ---')
        print(f'4 dots        detect_dots            {timing(lambda: detect_dots(dots), repeats)}')
        print(f'sphere        measure_blob           '
              f'{timing(lambda: measure_blob(sphere, cam), repeats)}')
        print(f'CC sphere     measure_blob + marks   '
              f'{timing(lambda: detect_marks(cc) and measure_blob(cc, cam), repeats)}')
    print('--- centroid accuracy, 4 dots r = 6 px, 640x480, 50 frames of random sub-pixel '
          'offsets ---')
    rng = np.random.default_rng(0)
    for sigma in (0.0, 2.0, 5.0):
        errs = []
        for k in range(50):
            truth = four_dots(640, 480) + rng.uniform(-0.5, 0.5, (4, 2))
            det = detect_dots(dots_image(truth, 6.0, background=20, level=220,
                                         noise_sigma=sigma, seed=k))
            d = np.linalg.norm(det.centroids[:, None] - truth[None], axis=2)
            errs.append(d.min(axis=0))
        e = np.concatenate(errs)
        print(f'sigma {sigma:3.0f} grey levels: mean {e.mean():.4f} px  max {e.max():.4f} px')


if __name__ == '__main__':
    main()
