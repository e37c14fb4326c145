"""
Tag backends on real photos: detection rate, corner accuracy against independent references, time.

Run: ``python bench/bench_tag_backends.py [--reps N] [--quick]``.  The photos
and renders of ``test/data/tags`` (MANIFEST.md: the ViSP AprilTag photo, the
OpenCV tutorial photo, ViSP's rendered benchmark images) with their reference
corners (ViSP's AprilTag detections, ``cv2.cornerSubPix`` checked by eye).
Methods: plain ``cv2.aruco`` with its default settings (no refinement, and
with ``CORNER_REFINE_SUBPIX``); ``pupil-apriltags`` (AprilTag 3) as it is;
vs_ros' detector with each backend (``aruco``: our settings plus OpenCV's
defaults, edge fit; ``aruco`` without the second pass; ``apriltag3``: its
decoding, our edge fit).  For each: tags found / tags a human accepts,
median and max corner error (px) against the reference.

Time per frame at VGA (the 640×480 photo) and 1080p (ViSP's 1920×1080
render when ``visp-images-data`` is unpacked at ``--visp``, else the photo
resized to 1920×1080), interleaved rounds, with the floor measured in the
same run beside each figure: one ``cv2.adaptiveThreshold`` pass (13 px
window) over the same frame — every detector here thresholds the frame at
least once — and the ratio to it.  Benchmark on an idle machine.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import sys

import cv2
import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / 'test' / 'core' / 'vision'))

from machine import interleaved, load_average, machine_info  # noqa: E402, I100
from test_vision_tags_photos import gray, PHOTOS, reference  # noqa: E402
from vs_ros.core.vision.tags import _apriltag3, dictionary, TagDetector  # noqa: E402

#: where Debian's visp-images-data installs ViSP's images (VISP_INPUT_IMAGE_PATH overrides)
VISP = str(Path(os.environ.get('VISP_INPUT_IMAGE_PATH', '/usr/share/visp-images-data'))
           / 'ViSP-images' / 'AprilTag' / 'benchmark' / '1920x1080' / 'tag36_11_1920x1080.png')


def _plain(dic: str, subpix: bool):
    p = cv2.aruco.DetectorParameters()
    if subpix:
        p.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    det = cv2.aruco.ArucoDetector(dictionary(dic), p)

    def run(img):
        corners, ids, _ = det.detectMarkers(img)
        if ids is None:
            return []
        return [(int(i), np.asarray(c, float).reshape(4, 2)) for c, i in zip(corners, ids.ravel())]
    return run


def _pupil(dic: str):
    fam = {'apriltag_36h11': 'tag36h11', 'apriltag_25h9': 'tag25h9',
           'apriltag_16h5': 'tag16h5'}.get(dic)
    if fam is None:
        return None
    det = _apriltag3(fam, 1)       # the cached one: pupil-apriltags crashes on freeing a second

    def run(img):
        return [(int(d.tag_id), np.asarray(d.corners, float)[[1, 0, 3, 2]] - 0.5)
                for d in det.detect(img)]
    return run


def _ours(dic: str, **kw):
    try:
        det = TagDetector(dic, **kw)
    except (ImportError, ValueError):
        return None
    return lambda img: [(d.id, d.corners) for d in det.detect(img)]


def methods(dic: str) -> dict:
    """Return ``{name: image → [(id, corners)]}`` for the dictionary (None: not available)."""
    out = {'cv2.aruco defaults': _plain(dic, False),
           'cv2.aruco defaults+subpix': _plain(dic, True)}
    try:
        out['pupil-apriltags'] = _pupil(dic)
    except ImportError:
        out['pupil-apriltags'] = None
    out['vs_ros aruco'] = _ours(dic)
    out['vs_ros aruco, one pass'] = _ours(dic, complete=False)
    out['vs_ros apriltag3'] = _ours(dic, backend='apriltag3')
    return out


def score(found, ref):
    """Return (reference tags found, corner errors of those)."""
    hit, errs = set(), []
    for i, c in found:
        r = ref.get(i)
        if r is not None and i not in hit and np.linalg.norm(c - r, axis=1).max() < 5.0:
            hit.add(i)
            errs.append(np.linalg.norm(c - r, axis=1))
    return len(hit), (np.concatenate(errs) if errs else np.zeros(0))


def accuracy() -> None:
    """Print per photo set (real, rendered) and method: found / accepted, median, max error."""
    for label, group in (('real photos', PHOTOS[:2]), ('ViSP renders', PHOTOS[2:])):
        tot: dict = {}
        for photo, dic, ref, conv in group:
            r = reference(ref, conv)
            img = gray(photo)
            for name, fn in methods(dic).items():
                t = tot.setdefault(name, [0, 0, []])
                t[1] += len(r)
                if fn is None:
                    continue
                n, e = score(fn(img), r)
                t[0] += n
                t[2].append(e)
        print(f'\n--- {label} ({", ".join(p[0] for p in group)}) ---')
        print(f'{"method":<28} {"found":>8} {"median px":>10} {"max px":>8}')
        for name, (n, total, errs) in tot.items():
            e = np.concatenate(errs) if errs else np.zeros(0)
            med = f'{np.median(e):10.3f}' if e.size else f'{"—":>10}'
            mx = f'{e.max():8.3f}' if e.size else f'{"—":>8}'
            print(f'{name:<28} {n:>3}/{total:<4} {med} {mx}')
    print("(real photos: 12 AprilTag 36h11 against ViSP's AprilTag detections, 6 ArUco "
          'against cornerSubPix; pupil-apriltags / apriltag3 decode no ArUco 6x6)')


def renders(poses: int) -> None:
    """Print found / rendered and corner errors against the renderer's exact corners, by tilt."""
    import bench_tags
    print(f'\n--- renders (bench_tags: 36h11 0.2 m, 1 m, noise 2, blur 0.7, {poses} poses per '
          'tilt), exact corners ---')
    print(f'{"tilt":<6}{"method":<28} {"found":>8} {"median px":>10} {"max px":>8}')
    fns = methods('apriltag_36h11')
    for tilt in (0.0, 40.0, 60.0, 70.0, 75.0):
        rng = np.random.default_rng(int(tilt) + 7)
        tot = {name: [0, 0, []] for name in fns}
        k = 0
        while tot[next(iter(tot))][1] < poses and k < 5 * poses:
            k += 1
            img, gt = bench_tags.render('perspective', bench_tags.pose(rng, 1.0, tilt, 0.1),
                                        2.0, 0.7, k)
            if not gt.visible.all():
                continue
            ref = {7: gt.uv}
            for name, fn in fns.items():
                t = tot[name]
                t[1] += 1
                if fn is not None:
                    n, e = score(fn(img), ref)
                    t[0] += n
                    t[2].append(e)
        for j, (name, (n, total, errs)) in enumerate(tot.items()):
            e = np.concatenate(errs) if errs else np.zeros(0)
            med = f'{np.median(e):10.3f}' if e.size else f'{"—":>10}'
            mx = f'{e.max():8.3f}' if e.size else f'{"—":>8}'
            label = f'{tilt:.0f}°' if j == 0 else ''
            print(f'{label:<6}{name:<28} {n:>3}/{total:<4} {med} {mx}')


def timing(reps: int, visp: str) -> None:
    """Print the median ms per frame of each method at VGA and 1080p beside the floor."""
    vga = gray('AprilTag.png')
    big = cv2.imread(visp, cv2.IMREAD_GRAYSCALE) if visp and os.path.exists(visp) else None
    what = 'ViSP 1080p render' if big is not None else 'the photo resized'
    if big is None:
        big = cv2.resize(vga, (1920, 1080), interpolation=cv2.INTER_CUBIC)
    for label, img in (('640×480 (photo)', vga), (f'1920×1080 ({what})', big)):
        cands = {name: (lambda fn=fn: fn(img)) for name, fn in methods('apriltag_36h11').items()
                 if fn is not None}
        cands['floor: adaptiveThreshold'] = lambda: cv2.adaptiveThreshold(
            img, 255, cv2.ADAPTIVE_THRESH_MEAN_C, cv2.THRESH_BINARY_INV, 13, 7)
        res = interleaved(cands, rounds=reps, per_round=3)
        fl = float(np.median(res.pop('floor: adaptiveThreshold'))) * 1e3
        print(f'\n--- time per frame, {label}; floor (one adaptive threshold, this run) '
              f'{fl:.3f} ms ---')
        for name, t in res.items():
            ms = float(np.median(t)) * 1e3
            print(f'{name:<28} {ms:8.2f} ms   p90 {np.percentile(t, 90) * 1e3:8.2f} ms   '
                  f'{ms / fl:6.1f}× floor')


def main(argv=None) -> int:
    """Print the accuracy tables and the timing."""
    ap = argparse.ArgumentParser(description=__doc__.strip().split('\n')[0])
    ap.add_argument('--reps', type=int, default=10, help='interleaved timing rounds (10)')
    ap.add_argument('--poses', type=int, default=10, help='rendered poses per tilt (10)')
    ap.add_argument('--quick', action='store_true', help='2 poses, 1 timing round (a smoke run)')
    ap.add_argument('--visp', default=VISP, help='ViSP 1920×1080 benchmark image, if present')
    a = ap.parse_args(argv)
    print(machine_info())
    print(f'load average: {load_average()}')
    accuracy()
    renders(2 if a.quick else a.poses)
    timing(1 if a.quick else a.reps, a.visp)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
