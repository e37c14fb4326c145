"""
Benchmark of image feature extraction: ms per frame and centroid accuracy.

Run: ``python bench/bench_extraction.py`` (a minute or two).  Images come from
:mod:`vs_ros.core.vision.synthetic` (area-sampled, exact ground truth).

``python bench/bench_extraction.py --accuracy`` prints only the accuracy tables
rendered with the real simulator (:class:`~vs_ros.core.sim.render.Renderer`):
dot centroid errors per camera model and noise level (issue 5a), and the
relative error of ``O/R`` from the extracted sphere moments (issue 5b).
"""

from __future__ import annotations

import os
import platform
import sys
import time

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))

from vs_ros.core.cameras.factory import make_camera  # noqa: E402
from vs_ros.core.cameras.perspective import PerspectiveCamera  # noqa: E402
from vs_ros.core.features.spheres import SphereCentre  # noqa: E402
from vs_ros.core.sim.render import Renderer  # noqa: E402
from vs_ros.core.sim.scene import PointSet, Scene, Sphere  # noqa: E402
from vs_ros.core.vision.blobs import measure_blob  # noqa: E402
from vs_ros.core.vision.dots import detect_dots  # noqa: E402
from vs_ros.core.vision.marks import detect_marks  # noqa: E402
from vs_ros.core.vision.spherical_moments import measure_spherical_moments  # noqa: E402
from vs_ros.core.vision.synthetic import (add_noise, dots_image, draw_disc,  # noqa: E402
                                          draw_sphere, quantize)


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


#: the four camera models of the accuracy tables (640×480)
ACCURACY_CAMERAS = {
    'perspective': {'model': 'perspective', 'fu': 500.0, 'width': 640, 'height': 480},
    'hyperbolic xi=0.8': {'model': 'hyperbolic', 'xi': 0.8, 'fu': 300.0, 'width': 640,
                          'height': 480},
    'paracatadioptric': {'model': 'paracatadioptric', 'fu': 200.0, 'width': 640, 'height': 480},
    'equidistant fish-eye': {'model': 'equidistant', 'fu': 250.0, 'width': 640, 'height': 480},
}


def random_dots(rng, cam, n: int = 4, margin: float = 20.0, min_sep: float = 40.0):
    """Return ``n`` camera-frame points imaged by ``cam`` (``margin``, ``min_sep`` in px)."""
    P, uv = [], []
    while len(P) < n:
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        X = d * rng.uniform(0.5, 1.5)
        if not cam.sees(X[None])[0]:
            continue
        q = cam.project(X[None])[0]
        if not (np.all(np.isfinite(q)) and cam.in_image(q[None], margin)[0]):
            continue
        if uv and np.min(np.linalg.norm(np.array(uv) - q, axis=1)) < min_sep:
            continue
        P.append(X)
        uv.append(q)
    return np.array(P)


def dot_accuracy(frames: int = 30) -> None:
    """Issue 5a: detect_dots centroid error (px) on rendered point sets, per camera model."""
    print(f'--- dot centroid error (px), Renderer + detect_dots, 4 dots per frame, {frames} '
          'random frames, 640x480, background 20, dots 220 ---')
    print(f'{"camera":22s} {"dot mode":22s} {"sigma":>5s} {"mean px":>9s} {"max px":>9s} '
          f'{"lost":>5s}')
    cases = [(name, 'image_disc') for name in ACCURACY_CAMERAS] + [('perspective', 'sphere')]
    for name, mode in cases:
        cam = make_camera(ACCURACY_CAMERAS[name])
        rays = Renderer(cam, Scene([])).rays
        for sigma in (0.0, 2.0, 5.0):
            rng = np.random.default_rng(7)
            errs, lost = [], 0
            for k in range(frames):
                P = random_dots(rng, cam)
                # 'sphere' dots: 3D balls sized to image about 6 px in radius
                radius = 6.0 / cam.intrinsics.fu * float(np.median(P[:, 2]))
                pts = PointSet(P, radius=max(radius, 1e-3))
                r = Renderer(cam, pts, background=20, foreground=220, noise_sigma=sigma,
                             seed=k, dot_mode=mode, dot_radius_px=6.0, rays=rays)
                truth = r.ground_truth(np.eye(4))[0].uv
                det = detect_dots(r.render(np.eye(4)), min_area=10)
                if len(det) == 0:
                    lost += len(truth)
                    continue
                d = np.linalg.norm(det.centroids[:, None] - truth[None], axis=2).min(axis=0)
                lost += int(np.sum(d > 3.0))
                errs.append(d[d <= 3.0])
            e = np.concatenate(errs) if errs else np.array([np.nan])
            print(f'{name:22s} {mode:22s} {sigma:5.0f} {e.mean():9.4f} {e.max():9.4f} '
                  f'{lost:5d}')


def sphere_accuracy(poses: int = 10) -> None:
    """Issue 5b: relative error of O/R from the extracted sphere moments, noise-free."""
    print(f'--- O/R from extracted sphere moments, noise-free 640x480, R = 0.1 m, {poses} '
          'poses (image radius >= 30 px); relative error |s - O/R| / |O/R| ---')
    print(f'{"camera":22s} {"route":44s} {"radius px":>11s} {"mean":>9s} {"max":>9s}')
    for name in ('perspective', 'hyperbolic xi=0.8', 'paracatadioptric'):
        cam = make_camera(ACCURACY_CAMERAS[name])
        xi = float(getattr(cam, 'xi', 0.0))
        rays = Renderer(cam, Scene([])).rays
        rng = np.random.default_rng(3)
        rows = {'measure_blob -> ellipse moments (2.56-2.58)': [],
                'spherical moments -> eta g_d (2.105)': []}
        radii = []
        while len(radii) < poses:
            d = rng.normal(size=3)
            d[2] = abs(d[2]) + (1.0 if name == 'perspective' else 0.0)
            cO = d / np.linalg.norm(d) * rng.uniform(0.35, 0.8)
            if not cam.sees(cO[None])[0]:
                continue
            img = Renderer(cam, Sphere(cO, 0.1), background=20, rays=rays).render(np.eye(4))
            blob = measure_blob(img, cam)
            if not blob.valid or np.sqrt(blob.area / np.pi) < 30.0:
                continue
            sm = measure_spherical_moments(img, cam)
            if not sm.valid:
                continue
            truth = cO / 0.1
            radii.append(np.sqrt(blob.area / np.pi))
            est = (SphereCentre.from_ellipse_moments(blob.metric, xi),
                   SphereCentre.from_spherical_moments(sm.m))
            for key, s in zip(rows, est):
                rows[key].append(np.linalg.norm(s - truth) / np.linalg.norm(truth))
        rr = f'{min(radii):4.0f}-{max(radii):4.0f}'
        for key, e in rows.items():
            e = np.array(e)
            print(f'{name:22s} {key:44s} {rr:>11s} {e.mean():9.2e} {e.max():9.2e}')


if __name__ == '__main__':
    if '--accuracy' not in sys.argv[1:]:
        main()
    dot_accuracy()
    sphere_accuracy()
