"""
The dots extractor on real recordings (issue 30): found with no start, tracked, never swapped.

Frames and independent references: test/data/dots/MANIFEST.md.  Every test
runs on the kept frames; the full clips are used too when ViSP's image data is
installed (``VS_ROS_VISP_IMAGES`` or /usr/share/visp-images-data/ViSP-images).
The stage gets only the target's layout (a square for mire-2, a ring of twelve
for the cube's face) and the defaults: no start position, no area bounds.
"""

import os
from pathlib import Path

import cv2
import numpy as np
import pytest

from vs_ros.core.kinds.points.extraction import ExtractionStage

DATA = Path(__file__).resolve().parents[2] / 'data' / 'dots'
SQUARE = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float) * 50 + 200
RING12 = np.array([[i, 0] for i in range(4)] + [[3, i] for i in range(1, 4)]
                  + [[i, 3] for i in (2, 1, 0)] + [[0, i] for i in (2, 1)], float) * 30 + 100
CLIPS = {'mire-2': (SQUARE, 1, 501), 'cube': (RING12, 0, 79)}


def _visp_dir():
    for d in (os.environ.get('VS_ROS_VISP_IMAGES'), '/usr/share/visp-images-data/ViSP-images'):
        if d and Path(d).is_dir():
            return Path(d)
    return None


def _frames(clip, full=False):
    """Return ``(first frame number, [frames])`` of the kept subset or of the full clip."""
    if full:
        d = _visp_dir()
        if d is None or not (d / clip).is_dir():
            pytest.skip('ViSP image data not installed (VS_ROS_VISP_IMAGES)')
        files = sorted((d / clip).glob('image.*.pgm'))
    else:
        files = sorted((DATA / clip).glob('image.*.png'))
    assert files, clip
    first = int(files[0].stem.split('.')[-1])
    return first, [cv2.imread(str(f), cv2.IMREAD_GRAYSCALE) for f in files]


def _reference(clip):
    a = np.genfromtxt(DATA / clip / 'reference.csv', delimiter=',', skip_header=1)
    return {int(r[0]): r[1:].reshape(-1, 2) for r in a}


def _track(clip, full=False, **kw):
    layout, _, _ = CLIPS[clip]
    first, frames = _frames(clip, full)
    stage = ExtractionStage(len(layout), layout, **kw)
    out = []
    for img in frames:
        stage.process(img)
        r = stage.last
        out.append((r.status, np.where(r.valid[:, None], r.uv, np.nan)))
    return first, out


def _score(clip, first, tracked):
    """Return ``(acquired frame index, fraction within 1 px, swaps, reference dot-frames)``."""
    ref = _reference(clip)
    acquired = next(i for i, (_, uv) in enumerate(tracked) if np.isfinite(uv).all())
    r0 = ref[first + acquired]
    uv0 = tracked[acquired][1]
    # the stage's ids ↔ the reference's labels, fixed once at acquisition (a symmetric
    # target's numbering is a convention; keeping it is what counts)
    label = [int(np.nanargmin(np.linalg.norm(r0 - p, axis=1))) for p in uv0]
    assert sorted(label) == list(range(len(label)))
    within = swaps = total = 0
    for i, (_, uv) in enumerate(tracked):
        r = ref[first + i]
        for k, p in enumerate(uv):
            if not np.isfinite(r[label[k]]).all():
                continue
            total += 1
            if not np.isfinite(p).all():
                continue
            d = np.linalg.norm(r - p, axis=1)
            if np.nanargmin(d) != label[k]:
                swaps += 1
            elif d[label[k]] <= 1.0:
                within += 1
    return acquired, within / total, swaps, total


@pytest.mark.parametrize('clip', sorted(CLIPS))
@pytest.mark.parametrize('initial', ['marked', 'model'])
def test_real_clip_is_acquired_by_the_third_frame_and_tracked_within_a_pixel(clip, initial):
    first, tracked = _track(clip, initial=initial)
    acquired, frac, swaps, total = _score(clip, first, tracked)
    assert acquired <= 2, tracked[:3]
    assert swaps == 0
    assert frac >= 0.98, (frac, total)


@pytest.mark.parametrize('clip', sorted(CLIPS))
def test_full_real_clip(clip):
    first, tracked = _track(clip, full=True)
    acquired, frac, swaps, total = _score(clip, first, tracked)
    assert acquired <= 2 and swaps == 0 and frac >= 0.98, (acquired, swaps, frac, total)


def test_a_bright_mark_that_is_not_a_target_point_is_not_taken_for_one():
    # mire-2's large central disc is the brightest, largest blob of every frame
    first, frames = _frames('mire-2')
    stage = ExtractionStage(4, SQUARE)
    stage.process(frames[0])
    ref = _reference('mire-2')[first]
    d = np.linalg.norm(stage.last.uv[:, None] - ref[None], axis=2).min(axis=1)
    assert (d < 1.0).all()


def test_the_first_assignment_of_main_never_starts_in_clutter():
    # what the issue measured on main: a first assignment that expects exactly the
    # target's blobs (here 'rigid' on one global threshold) waits for ever
    first, frames = _frames('mire-2')
    stage = ExtractionStage(4, SQUARE, initial='rigid', detector='global')
    for img in frames[:10]:
        stage.process(img)
        assert stage.last.status == 'searching'
