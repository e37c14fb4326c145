"""
Ellipses from sub-pixel edge points: exact renders with occluders and the border, real photos.

Synthetic: an analytically supersampled filled ellipse (exact coverage,
blur, noise), so the true moments are known (thesis B.12).  Real: ViSP's
``ellipse-1`` photos (a white ellipse running out of the image) against the
Canny edge pixels (OpenCV, not the code under test) and ``circle.png``
against its own drawing (``circle.fig``); test/data/ellipses/MANIFEST.md.
"""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from vs_ros.core.kinds.sphere.extraction import _ellipse_of, SphereExtractionStage
from vs_ros.core.vision.ellipse_edges import _residuals, ellipse_moments, refine_ellipse

DATA = Path(__file__).resolve().parents[2] / 'data' / 'ellipses'


def render(W, H, c, ax, ang, ss=8, occ=None, occ_level=90, blur=0.8, noise=2.0, seed=0,
           fg=220, bg=40):
    """Render a filled ellipse (``fg`` on ``bg``), ``ss``² samples a pixel; ``occ`` a card."""
    o = (np.arange(ss) + 0.5) / ss - 0.5
    U, V = np.meshgrid((np.arange(W)[:, None] + o).ravel(), (np.arange(H)[:, None] + o).ravel())
    cs, sn = np.cos(ang), np.sin(ang)
    x, y = cs * (U - c[0]) + sn * (V - c[1]), -sn * (U - c[0]) + cs * (V - c[1])
    big = np.where((x / ax[0]) ** 2 + (y / ax[1]) ** 2 <= 1, fg, bg).astype(float)
    if occ is not None:
        big[(U >= occ[0]) & (U < occ[2]) & (V >= occ[1]) & (V < occ[3])] = occ_level
    img = big.reshape(H, ss, W, ss).mean(axis=(1, 3))
    if blur:
        img = cv2.GaussianBlur(img, (0, 0), blur)
    img = img + np.random.default_rng(seed).normal(0.0, noise, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8)


C, AX, ANG = (150.3, 120.7), (60.0, 35.0), 0.5
CASES = {                               # name: (centre, occluder, occluder level)
    'whole': (C, None, 90),
    'occluded 25 % by a grey card': (C, (185, 40, 260, 200), 90),
    'occluded 30 % by a black card': (C, (175, 40, 260, 200), 10),
    'cut by the border (a third out)': ((290.0, 120.7), None, 90),
}


def moment_errors(m, c):
    """Centre error (px) and the axes' error (px) derived from the second moments."""
    want = np.array(ellipse_moments(c, AX, ANG))
    got = np.asarray(m)
    _, axes, _ = _ellipse_of(got)
    return np.abs(got[:2] - want[:2]).max(), np.abs(np.array(axes) - AX).max()


@pytest.mark.parametrize('name', sorted(CASES))
def test_refined_ellipse_on_exact_renders(name):
    """From a prediction 5 px and 10 % off: centre within 0.1 px, axes within 0.15 px."""
    c, occ, level = CASES[name]
    img = render(320, 240, c, AX, ANG, occ=occ, occ_level=level)
    fit = refine_ellipse(img, (c[0] + 4, c[1] - 3), (AX[0] * 0.9, AX[1] * 1.1), ANG + 0.1)
    assert fit is not None
    dc, da = moment_errors(fit.moments, c)
    assert dc < 0.1 and da < 0.15, (name, dc, da)
    assert fit.rms < 0.2
    assert (fit.coverage > 0.95) == (name == 'whole'), fit.coverage


def test_half_hidden_or_lost_ellipse_is_refused():
    """Under half the rim seen, or nothing there: None, not a guess."""
    img = render(320, 240, C, AX, ANG)
    assert refine_ellipse(img, C, AX, ANG, min_coverage=0.5) is not None
    half = render(320, 240, (330.0, 120.7), AX, ANG)         # 80 % out of the image
    assert refine_ellipse(half, (330.0, 120.7), AX, ANG, min_coverage=0.5) is None
    assert refine_ellipse(np.full((240, 320), 40, np.uint8), C, AX, ANG) is None


def test_dark_polarity_and_bad_input():
    """A dark ellipse on a bright ground with polarity='dark'; bad input raises ValueError."""
    img = render(320, 240, C, AX, ANG, fg=30, bg=200)
    fit = refine_ellipse(img, (C[0] + 3, C[1]), AX, ANG, polarity='dark')
    assert fit is not None and moment_errors(fit.moments, C)[0] < 0.1
    with pytest.raises(ValueError, match='polarity'):
        refine_ellipse(img, C, AX, ANG, polarity='grey')
    with pytest.raises(ValueError, match='positive axes'):
        refine_ellipse(img, C, (0.0, 3.0), ANG)
    with pytest.raises(ValueError, match='finite'):
        refine_ellipse(img, (np.nan, 1.0), AX, ANG)
    with pytest.raises(ValueError, match='2-D'):
        refine_ellipse(np.zeros((4, 4, 3), np.uint8), C, AX, ANG)


def test_sphere_stage_edges_policy_on_renders():
    """
    sphere.truncated='edges': whole blobs by their region, cut or occluded ones by the rim.

    The region's moments of an occluded blob are biased (here by 11 px: the
    area test takes the occluder's outline for rim and passes it); the
    edges policy recovers the true ellipse, its quality the seen share of the rim.
    """
    st = SphereExtractionStage(truncated='edges')
    m = st.process(render(320, 240, C, AX, ANG))
    assert st.reason == 'region' and m.valid
    assert moment_errors(m.values, C)[0] < 0.05
    occ = render(320, 240, C, AX, ANG, occ=(175, 40, 260, 200), occ_level=10)
    old = SphereExtractionStage(truncated='lost').process(occ)
    assert not old.valid or moment_errors(old.values, C)[0] > 5.0   # the region: biased
    m = st.process(occ)
    assert st.reason == 'edges' and m.valid and 0.5 < m.quality[0] < 0.9
    dc, da = moment_errors(m.values, C)
    assert dc < 0.1 and da < 0.15
    border = (290.0, 120.7)
    m = st.process(render(320, 240, border, AX, ANG))
    assert st.reason == 'edges' and moment_errors(m.values, border)[0] < 0.1
    st.reset()
    m = st.process(np.full((240, 320), 40, np.uint8))
    assert not m.valid and st.reason != 'edges'
    with pytest.raises(ValueError, match='truncated'):
        SphereExtractionStage(truncated='guess')


def _canny_rim(g):
    e = cv2.Canny(g, 50, 150, L2gradient=True)
    e[:3], e[-3:], e[:, :3], e[:, -3:] = 0, 0, 0, 0
    v, u = np.nonzero(e)
    return np.column_stack([u, v]).astype(float)


@pytest.mark.parametrize('frame', ['0001', '0016', '0031'])
def test_real_ellipse_running_out_of_the_image(frame):
    """
    The photos of a white ellipse cut by the border (ViSP): the rim fitted, not lost.

    Reference: OpenCV's Canny edge pixels (integer positions, so ±½ px):
    >= 95 % within 1 px of the fitted ellipse, median <= 0.4 px; frames
    0001 and 0016 also against ``cv2.fitEllipse`` of those pixels (all the
    visible rim within 0.1 px; on 0031's shorter arc that plain fit fails).
    """
    g = cv2.imread(str(DATA / f'ellipse-1_{frame}.png'), cv2.IMREAD_GRAYSCALE)
    st = SphereExtractionStage(truncated='edges')
    m = st.process(g)
    assert m.valid and st.reason == 'edges', st.reason
    e = _ellipse_of(m.values)
    d = np.abs(_residuals(_canny_rim(g), *e))
    assert (d < 1.0).mean() >= 0.95 and np.median(d) <= 0.4
    assert not SphereExtractionStage(truncated='lost').process(g).valid
    ref = json.loads((DATA / 'reference.json').read_text())['ellipses'][f'ellipse-1_{frame}.png']
    if frame != '0031':
        t = np.linspace(0, 2 * np.pi, 720, endpoint=False)
        a, b = ref['axes']
        th = np.radians(ref['angle_deg'])
        pts = np.column_stack([a * np.cos(t), b * np.sin(t)]) @ np.array(
            [[np.cos(th), np.sin(th)], [-np.sin(th), np.cos(th)]]) + ref['centre']
        h, w = g.shape
        vis = (pts[:, 0] >= 3) & (pts[:, 0] <= w - 4) & (pts[:, 1] >= 3) & (pts[:, 1] <= h - 4)
        assert np.abs(_residuals(pts[vis], *e)).max() < 0.1


def test_real_occluded_disc_against_its_drawing():
    """
    The drawing of a disc with a notch (ViSP, binary): the notch rejected, not averaged in.

    Reference: ``circle.fig`` — centre (2625, 2025), radius 849 in fig
    units; its frame (300…5475, 375…4125) is the image's white border
    (columns 0…345, rows 1…251): 15 units per pixel, so centre (155.0,
    111.0) px and radius 56.6 px, to ±½ px (the raster's convention, binary edges).
    """
    g = cv2.imread(str(DATA / 'circle.png'), cv2.IMREAD_GRAYSCALE).copy()
    g[:3], g[-3:], g[:, :3], g[:, -3:] = 0, 0, 0, 0            # the drawing's frame
    region = SphereExtractionStage(truncated='lost')
    _, (ra, rb), _ = _ellipse_of(region.process(g).values)
    assert abs(ra - 56.6) > 3.0                                 # the region: biased by the notch
    st = SphereExtractionStage(truncated='edges')
    m = st.process(g)
    assert st.reason == 'edges' and 0.8 < m.quality[0] < 0.97
    centre, (a, b), _ = _ellipse_of(m.values)
    assert np.abs(centre - [155.0, 111.0]).max() < 0.6
    assert abs(a - 56.6) < 0.6 and abs(b - 56.6) < 0.6


def test_circle_stage_edges_policy_cut_and_occluded():
    """
    3D-circle stage, truncated='edges': a cut or occluded disc measured from its refined rim.

    Reference: the same disc whole (the region's moments, exact on these
    renders).  Cut by the border (the right 90 px of the image removed) and
    hidden 30 % by a black card: centre within 0.15 px, second moments and
    the spherical area within 1.5 %.  The ``lost`` policy loses the cut disc
    and takes the occluded one at face value (its moments off by > 10 %).
    """
    from vs_ros.core.cameras.base import Intrinsics
    from vs_ros.core.cameras.perspective import PerspectiveCamera
    from vs_ros.core.kinds.circle.extraction import CircleExtractionStage
    cam = PerspectiveCamera(Intrinsics(400.0, 400.0, 159.5, 119.5, 320, 240))

    def close(m, ref):
        assert m.valid
        assert np.abs(m.values[:2] - ref.values[:2]).max() < 0.15
        rel = np.abs(m.values[2:6] - ref.values[2:6]) / np.abs(ref.values[2:6])
        assert rel[[0, 2, 3]].max() < 0.015, rel          # n20, n02, sm.000

    for c, img in (((200.0, 120.7), lambda im: im[:, :230].copy()),
                   ((150.3, 120.7), None)):
        whole = render(320, 240, c, AX, ANG)
        ref = CircleExtractionStage(cam).process(whole)
        assert ref.valid
        if img is None:
            seen = render(320, 240, c, AX, ANG, occ=(175, 40, 260, 200), occ_level=10)
        else:
            seen = img(whole)
        old = CircleExtractionStage(cam).process(seen)
        assert not old.valid or np.abs((old.values[2:5] - ref.values[2:5])
                                       / ref.values[2:5]).max() > 0.1
        st = CircleExtractionStage(cam, truncated='edges')
        m = st.process(seen)
        assert st.reason == 'edges' and 0.5 < m.quality[0] < 0.97
        close(m, ref)
        m = st.process(whole)                   # whole again: the region, as with 'lost'
        assert st.reason == 'ok' and np.allclose(m.values, ref.values)
    with pytest.raises(ValueError, match='truncated'):
        CircleExtractionStage(cam, truncated='fit')
