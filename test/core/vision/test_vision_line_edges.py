"""
Straight lines from sub-pixel edge points: exact renders (stripes, steps, occluders), real photos.

Synthetic: analytically supersampled half-planes and stripes, so the true
line is known.  Real: ViSP's ``line`` photos (a white card's straight edges
and a white stripe on a dark ground) against ``cv2.fitLine`` of OpenCV's
Canny pixels near the edge a human marked (test/data/lines/MANIFEST.md).
"""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from vs_ros.core.vision.line_edges import _clip_to_image, refine_line

DATA = Path(__file__).resolve().parents[2] / 'data'
TH, C = 0.4, 150.0
N = np.array([np.cos(TH), np.sin(TH)])        # the true line: N · (u, v) = C


def render(W=320, H=240, width=None, occ=None, ss=8, blur=0.8, noise=2.0, seed=0):
    """``width``: a bright stripe centred on the line, else the half-plane N·p < C bright."""
    o = (np.arange(ss) + 0.5) / ss - 0.5
    U, V = np.meshgrid((np.arange(W)[:, None] + o).ravel(), (np.arange(H)[:, None] + o).ravel())
    dist = U * N[0] + V * N[1] - C
    big = np.where(np.abs(dist) <= width / 2 if width else dist <= 0, 220, 40).astype(float)
    if occ is not None:
        big[(U >= occ[0]) & (U < occ[2]) & (V >= occ[1]) & (V < occ[3])] = occ[4]
    img = big.reshape(H, ss, W, ss).mean(axis=(1, 3))
    img = cv2.GaussianBlur(img, (0, 0), blur)
    img = img + np.random.default_rng(seed).normal(0, noise, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8)


def predicted(offset=3.0, turn=0.035):
    """Two points of a prediction ``offset`` px and ``turn`` rad off the true line."""
    n = np.array([np.cos(TH + turn), np.sin(TH + turn)])
    p = n * (C + offset)
    return p, p + 50.0 * np.array([-n[1], n[0]])


CASES = {
    'step edge': {'mode': 'step', 'kw': {}},
    'stripe 4 px': {'mode': 'ridge', 'kw': {'width': 4}},
    'stripe, half hidden by a bright card': {'mode': 'ridge',
                                             'kw': {'width': 4, 'occ': (100, 0, 180, 120, 220)}},
    'step, half hidden by a grey card': {'mode': 'step', 'kw': {'occ': (100, 0, 180, 120, 120)}},
}


@pytest.mark.parametrize('name', sorted(CASES))
def test_refined_line_on_exact_renders(name):
    """From a prediction 3 px and 2° off: within 0.06 px of the true line at both ends."""
    case = CASES[name]
    img = render(**case['kw'])
    fit = refine_line(img, *predicted(), mode=case['mode'])
    assert fit is not None
    err = fit.ends @ N - C
    assert np.abs(err).max() < 0.06, (name, err)
    hidden = 'hidden' in name
    assert (fit.fraction < 0.7) == hidden, fit.fraction
    # the visible extent: to the image border, or to the card's edge when hidden
    if hidden:
        assert fit.ends[:, 1].min() > 115
    else:
        assert fit.ends[:, 1].min() < 4 and fit.ends[:, 1].max() > 235


def test_line_partly_out_of_the_image_and_refusals():
    """A line crossing one corner of the image is followed; absent lines give None."""
    fit = refine_line(render(), [0.0, 0.0], [1.0, 0.0])      # prediction: the top row
    assert fit is None or np.abs(fit.ends @ N - C).max() > 1.0 or fit.fraction < 1.0
    assert refine_line(np.full((240, 320), 40, np.uint8), *predicted()) is None
    assert refine_line(render(), [-50.0, -50.0], [-60.0, -40.0]) is None    # outside
    with pytest.raises(ValueError, match='mode'):
        refine_line(render(), *predicted(), mode='edge')
    with pytest.raises(ValueError, match='distinct'):
        refine_line(render(), [1.0, 1.0], [1.0, 1.0])
    with pytest.raises(ValueError, match='2-D'):
        refine_line(np.zeros((3, 3, 3)), *predicted())
    span = _clip_to_image(np.array([10.0, 10.0]), np.array([1.0, 0.0]), 320, 240)
    assert span == (-10.0, 309.0)


def test_real_lines_against_canny():
    """
    The photos (ViSP): every marked edge, refined from its mark, within 0.5 px of the reference.

    Reference: ``cv2.fitLine`` of Canny's pixels within 3 px of the coarse
    mark (integer positions on one side of the step: allow 0.5 px), compared
    at the two ends of the line inside the image.
    """
    ref = json.loads((DATA / 'ellipses' / 'reference.json').read_text())['lines']
    n = 0
    for photo, lines in ref.items():
        g = cv2.imread(str(DATA / 'lines' / photo), cv2.IMREAD_GRAYSCALE)
        h, w = g.shape
        for r in lines:
            a, b = (np.asarray(p, float) for p in r['coarse'])
            fit = refine_line(g, a + [2.0, 0.0], b + [-1.0, 0.0], mode='step')
            assert fit is not None, photo
            p, d = np.asarray(r['point']), np.asarray(r['direction'])
            t0, t1 = _clip_to_image(p, d, w, h)
            ends = p + np.array([t0, t1])[:, None] * d
            assert np.abs(fit.distance(ends)).max() < 0.5, (photo, fit.distance(ends))
            assert fit.rms < 0.5
            n += 1
    assert n == 5


def test_span_limits_the_stations_to_the_segment():
    """span=0.25: only the predicted segment lengthened by a quarter is searched."""
    img = render()
    p0, p1 = predicted()
    d = (p1 - p0) / np.linalg.norm(p1 - p0)
    a, b = p0 + 60.0 * d, p0 + 120.0 * d                  # a 60 px segment of the line
    fit = refine_line(img, a, b, mode='step', span=0.25)
    assert fit is not None and np.abs(fit.ends @ N - C).max() < 0.06
    along = (fit.ends - a) @ d
    assert along.min() > -15.0 - 3.0 and along.max() < 60.0 + 15.0 + 3.0
    whole = refine_line(img, a, b, mode='step')
    assert np.ptp((whole.ends - a) @ d) > 200.0             # the whole line in the image
    with pytest.raises(ValueError, match='span'):
        refine_line(img, a, b, span=-1.0)
