"""
Tag corner accuracy against the renderer's exact ground truth, and detection time.

Run: ``python bench/bench_tags.py [--poses N] [--quick]``.  An AprilTag 36h11
of 0.2 m is ray cast (:mod:`vs_ros.core.sim.tag_scene`, 8 × 8 supersampling)
from random poses around a base condition — perspective f = 500 px 640×480,
1 m away (≈ 100 px wide), tilted 20°, Gaussian noise σ = 2 grey levels, blur
σ = 0.7 px — and one factor at a time is varied: distance, viewing angle,
noise, blur, camera model (perspective, unified ξ = 0.8, equidistant
fish-eye).  For each condition and corner refinement (``edges``: ours, the
great-circle edge fit through the camera model; ``apriltag`` and
``subpix``: OpenCV's, the AprilTag one shifted by −½ px) it prints the
detection rate and the median / 95th-percentile / max corner error (px,
Euclidean) against the exact projections.

Floor (same run): the ``edges`` error on the ideal image — noise- and
blur-free, fronto-parallel, 200 px wide at the image centre — i.e. what the
renderer's supersampling and the estimator leave when nothing degrades the
image.  Time: detection + refinement per 640×480 frame, beside the floor of
one ``cv2.adaptiveThreshold`` pass over the same frame.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from machine import machine_info  # noqa: E402, I100
from vs_ros.core.cameras.base import Intrinsics  # noqa: E402
from vs_ros.core.cameras.fisheye import FisheyeCamera  # noqa: E402
from vs_ros.core.cameras.perspective import PerspectiveCamera  # noqa: E402
from vs_ros.core.cameras.unified import UnifiedCamera  # noqa: E402
from vs_ros.core.geometry.se3 import exp_so3, inv, make_pose  # noqa: E402
from vs_ros.core.sim.render import Renderer  # noqa: E402
from vs_ros.core.sim.tag_scene import TagBoard  # noqa: E402
from vs_ros.core.vision.tags import TagDetector  # noqa: E402

SIDE = 0.2
CAMERAS = {
    'perspective': PerspectiveCamera(Intrinsics(500, 500, 319.5, 239.5, 640, 480)),
    'unified': UnifiedCamera(Intrinsics(900, 900, 319.5, 239.5, 640, 480), 0.8),
    'fisheye': FisheyeCamera(Intrinsics(250, 250, 319.5, 239.5, 640, 480), k=(1.0,)),
}
BASE = {'camera': 'perspective', 'distance': 1.0, 'tilt': 20.0, 'noise': 2.0, 'blur': 0.7}
AXES = {'distance': [0.5, 1.0, 2.0, 3.0, 4.0], 'tilt': [0.0, 20.0, 40.0, 60.0, 70.0],
        'noise': [0.0, 2.0, 5.0, 10.0], 'blur': [0.0, 0.7, 1.5, 2.5],
        'camera': ['perspective', 'unified', 'fisheye']}
METHODS = ('edges', 'apriltag', 'subpix')
_RAYS = {}


def pose(rng, distance: float, tilt_deg: float, offset: float = 0.15) -> np.ndarray:
    """``cTo``: the tag ``distance`` ahead, tilted by ``tilt`` about a random in-plane axis."""
    a = rng.uniform(0, 2 * np.pi)
    axis = np.array([np.cos(a), np.sin(a), 0.0])
    R = exp_so3(np.radians(tilt_deg) * axis) @ exp_so3([0, 0, rng.uniform(-np.pi, np.pi)])
    t = np.array([rng.uniform(-offset, offset) * distance,
                  rng.uniform(-offset, offset) * distance * 0.75, distance])
    return make_pose(R, t)


def render(cam_name: str, cTo, noise: float, blur: float, seed: int):
    """Image and exact corner pixels of the tag from ``cTo``."""
    cam = CAMERAS[cam_name]
    r = Renderer(cam, TagBoard.single('apriltag_36h11', 7, SIDE), supersample=8,
                 background=40, noise_sigma=noise, blur_sigma=blur, seed=seed,
                 rays=_RAYS.get(cam_name), sample_pattern='rooks')
    _RAYS[cam_name] = r.rays
    oTc = inv(cTo)
    gt = r.ground_truth(oTc)[0]
    return r.render(oTc), gt


def errors(img, gt, cam):
    """Return the four corner errors of each method, or None when it missed the tag."""
    out = {}
    for m in METHODS:
        det = TagDetector(refine=m, camera=cam if m == 'edges' else None).detect(img)
        out[m] = (np.linalg.norm(det[0].corners - gt.uv, axis=1)
                  if len(det) == 1 and det[0].id == 7 else None)
    return out


def run_condition(cond: dict, poses: int, seed: int):
    """Errors of every method over ``poses`` random poses of one condition."""
    rng = np.random.default_rng(seed)
    res = {m: [] for m in METHODS}
    found = dict.fromkeys(METHODS, 0)
    n = 0
    tries = 0
    while n < poses and tries < 5 * poses:
        tries += 1
        cTo = pose(rng, cond['distance'], cond['tilt'])
        img, gt = render(cond['camera'], cTo, cond['noise'], cond['blur'], seed + tries)
        if not gt.visible.all():
            continue
        n += 1
        for m, e in errors(img, gt, CAMERAS[cond['camera']]).items():
            if e is not None:
                found[m] += 1
                res[m].append(e)
    return n, found, {m: np.concatenate(v) if v else np.zeros(0) for m, v in res.items()}


def fmt(e: np.ndarray) -> str:
    """Median / p95 / max of corner errors."""
    if e.size == 0:
        return f'{"—":>7} {"—":>7} {"—":>7}'
    return f'{np.median(e):7.3f} {np.percentile(e, 95):7.3f} {e.max():7.3f}'


def floor(poses: int) -> np.ndarray:
    """Edge-fit errors on ideal images (no noise, no blur, fronto-parallel, 200 px wide)."""
    rng = np.random.default_rng(99)
    errs = []
    for k in range(poses):
        R = exp_so3([0, 0, rng.uniform(-np.pi, np.pi)])
        cTo = make_pose(R, [rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), 0.5])
        img, gt = render('perspective', cTo, 0.0, 0.0, k)
        e = errors(img, gt, CAMERAS['perspective'])['edges']
        if e is not None:
            errs.append(e)
    return np.concatenate(errs)


def timing(reps: int):
    """Median ms per frame: detection + edge refinement, and the adaptive-threshold floor."""
    rng = np.random.default_rng(5)
    img, _ = render('perspective', pose(rng, 1.0, 20.0), 2.0, 0.7, 1)
    det = TagDetector(camera=CAMERAS['perspective'])
    t_det, t_floor = [], []
    for _ in range(reps):
        t0 = time.perf_counter()
        det.detect(img)
        t_det.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        cv2.adaptiveThreshold(img, 255, cv2.ADAPTIVE_THRESH_MEAN_C, cv2.THRESH_BINARY_INV, 13, 7)
        t_floor.append(time.perf_counter() - t0)
    return 1e3 * np.median(t_det), 1e3 * np.median(t_floor)


def picture(path: str) -> None:
    """Write one tilted tag through the three camera models, detections drawn (docs/TAGS.md)."""
    from vs_ros.core.vision.overlay import draw_overlay
    cTo = make_pose(exp_so3([0.35, -0.3, 0.5]), [0.0, 0.0, 0.7])
    tiles = []
    for name, cam in CAMERAS.items():
        img, gt = render(name, cTo, 2.0, 0.7, 3)
        det = TagDetector(camera=cam).detect(img)
        tiles.append(draw_overlay(img, detections=[d.to_json() for d in det],
                                  desired=None, status=name))
    cv2.imwrite(path, cv2.cvtColor(np.concatenate(tiles, axis=1), cv2.COLOR_RGB2BGR))


def main(argv=None) -> int:
    """Print the accuracy tables and the timing."""
    ap = argparse.ArgumentParser(description=__doc__.strip().split('\n')[0])
    ap.add_argument('--poses', type=int, default=12, help='random poses per condition (12)')
    ap.add_argument('--quick', action='store_true', help='3 poses per condition')
    ap.add_argument('--image', default=None, metavar='PNG',
                    help='only write the picture of a tag through each camera model')
    a = ap.parse_args(argv)
    if a.image:
        picture(a.image)
        return 0
    poses = 3 if a.quick else a.poses
    print(machine_info())
    print(f'AprilTag 36h11, side {SIDE} m, {poses} poses per condition; base: '
          + ', '.join(f'{k} {v}' for k, v in BASE.items()))
    fl = floor(max(poses, 4))
    print(f'floor (edges, ideal image): median {np.median(fl):.4f} px, max {fl.max():.4f} px')
    hdr = f'{"condition":<22} {"method":<9} {"found":>7} {"median":>7} {"p95":>7} {"max":>7}'
    for axis, values in AXES.items():
        print(f'\n--- {axis} ---\n{hdr}')
        for v in values:
            cond = dict(BASE, **{axis: v})
            n, found, res = run_condition(cond, poses, seed=hash((axis, str(v))) % 10000)
            for m in METHODS:
                label = f'{axis}={v}' if m == METHODS[0] else ''
                print(f'{label:<22} {m:<9} {found[m]:>3}/{n:<3} {fmt(res[m])}')
    t_det, t_floor = timing(20 if not a.quick else 5)
    print(f'\ndetect + refine 640×480: {t_det:.2f} ms per frame; floor (one adaptive threshold '
          f'pass) {t_floor:.3f} ms; ratio {t_det / t_floor:.1f}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
