"""Tests of the ray-casting renderer against analytic and independent numeric references."""

from hypothesis import assume, given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera
from vs_ros.core.geometry.se3 import inv, make_pose, pose_from_tu
from vs_ros.core.sim.render import disc_coverage, Renderer
from vs_ros.core.sim.scene import (
    CCSphere, Circle3D, circle_conic, conic_ellipse, Line3D, PointSet, Scene, Sphere,
    sphere_conic)

try:
    from vs_ros.core.cameras.fisheye import FisheyeCamera
except ImportError:          # pragma: no cover - the fish-eye model is another module
    FisheyeCamera = None

PERSP = PerspectiveCamera.from_focal(500.0)
SMALL = Intrinsics(260.0, 250.0, 161.3, 118.7, 320, 240)


def _cameras():
    cams = [('perspective', PerspectiveCamera(SMALL)),
            ('unified-0.8', UnifiedCamera(SMALL, 0.8)),
            ('para', UnifiedCamera(Intrinsics(200.0, 200.0, 160.2, 119.6, 320, 240), 1.0))]
    if FisheyeCamera is not None:
        cams.append(('fisheye', FisheyeCamera(Intrinsics(150.0, 150.0, 159.7, 120.4, 320, 240),
                                              k=(1.0, -0.05))))
    return cams


CAMERAS = _cameras()
_RENDERERS = {}


def _renderer(name, cam, scene, **kw):
    """Build renderers sharing one ray cache per camera (the cache is the slow part)."""
    if name not in _RENDERERS:
        _RENDERERS[name] = Renderer(cam, Scene([]))
    return Renderer(cam, scene, rays=_RENDERERS[name].rays, **kw)


def _centroid(img, weight=1.0):
    w = np.asarray(img, float) / weight
    ii, jj = np.indices(w.shape)
    return np.array([(w * jj).sum(), (w * ii).sum()]) / w.sum(), w.sum()


# --- dots ------------------------------------------------------------------------
@settings(max_examples=15, deadline=None)
@given(st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(2.0, 4.0)),
       st.tuples(st.floats(-0.4, 0.4), st.floats(-0.4, 0.4), st.floats(-3.1, 3.1)))
def test_image_disc_dot_centroids_equal_the_projections(t, tu):
    """Check: image disc dot centroids equal the projections."""
    r = _renderer('p640', PERSP, PointSet.square())
    oTc = inv(pose_from_tu(t, tu))
    img = r.render(oTc)
    assert img.dtype == np.uint8 and img.shape == (480, 640)
    gt = r.ground_truth(oTc)[0]
    assume(np.all(PERSP.in_image(gt.uv, margin=8)))
    d = np.linalg.norm(gt.uv[:, None] - gt.uv[None], axis=-1) + 100 * np.eye(4)
    assume(d.min() > 12)
    ii, jj = np.indices(img.shape)
    for uv in gt.uv:
        win = (np.hypot(jj - uv[0], ii - uv[1]) < 6.5)
        c, mass = _centroid(np.where(win, img, 0))
        assert np.linalg.norm(c - uv) < 0.02
        assert mass / 255 == pytest.approx(np.pi * 16, rel=0.01)


def test_disc_coverage_is_the_disc_area():
    """Check: disc coverage is the disc area."""
    cov, _ = disc_coverage(np.array([[10.3, 7.8], [20.5, 20.5]]), 4.0, 4, 50, 50)
    assert np.allclose(cov.sum(axis=(1, 2)), np.pi * 16, rtol=2e-3)
    assert cov.max() == pytest.approx(1.0) and cov.min() == 0.0


def test_sphere_dots_have_the_sphere_ellipse_centroid():
    """Check: sphere dots have the sphere ellipse centroid."""
    pts = PointSet([[0.3, -0.2, 0.0], [-0.25, 0.1, 0.1]], radius=0.06)
    r = Renderer(PERSP, pts, dot_mode='sphere')
    oTc = inv(make_pose(np.eye(3), [0.05, 0.0, 1.0]))
    img = r.render_float(oTc)
    gt = r.ground_truth(oTc)[0]
    ii, jj = np.indices(img.shape)
    for cP, uv in zip(gt.cP, gt.uv):
        ell = conic_ellipse(sphere_conic(cP, 0.06, 0.0))
        g = 500 * ell['center'] + [PERSP.intrinsics.u0, PERSP.intrinsics.v0]
        win = np.hypot(jj - uv[0], ii - uv[1]) < 45
        c, mass = _centroid(np.where(win, img, 0), 255)
        assert np.linalg.norm(c - g) < 0.02
        assert mass == pytest.approx(ell['area'] * 500 ** 2, rel=2e-3)
        # the blob centre is not the centre's projection (off-axis perspective)
        assert np.linalg.norm(g - uv) > 0.3


# --- spheres through every camera --------------------------------------------------
def _fine_reference(cam, cO, R, box, n=10):
    """
    Area and centroid (px) of a sphere image from an n×n grid per pixel (independent).

    Only the pixels of ``box = (col0, col1, row0, row1)`` are sampled.
    """
    o = cO / np.linalg.norm(cO)
    ca = np.sqrt(1 - (R / np.linalg.norm(cO)) ** 2)
    off = (np.arange(n) + 0.5) / n - 0.5
    u = (np.arange(box[0], box[1] + 1)[:, None] + off).reshape(-1)
    v = (np.arange(box[2], box[3] + 1)[:, None] + off).reshape(-1)
    uu, vv = np.meshgrid(u, v)
    uv = np.stack([uu.ravel(), vv.ravel()], axis=1)
    ok = cam.can_lift(uv)
    rays = np.zeros((len(uv), 3))
    rays[ok] = cam.lift(uv[ok])
    ok[ok] = cam.sees(rays[ok])
    inside = ok & (rays @ o >= ca)
    area = inside.sum() / n ** 2
    return area, uv[inside].sum(axis=0) / n ** 2 / area


@pytest.mark.parametrize('name,cam', CAMERAS, ids=[c[0] for c in CAMERAS])
def test_sphere_silhouette_area_and_centroid(name, cam):
    """Check: sphere silhouette area and centroid."""
    sphere = Sphere([0.0, 0.0, 0.0], 0.15)
    oTc = inv(pose_from_tu([0.12, -0.08, 0.9], [0.1, -0.2, 0.05]))
    r = _renderer(name, cam, sphere)
    img = r.render(oTc)
    c, area = _centroid(img, 160)
    gt = r.ground_truth(oTc)[0]
    if gt.ellipse is not None:                   # perspective / unified: thesis 2.41, 2.55
        ref_area, ref_c = gt.ellipse['area'], gt.ellipse['center']
    else:
        rows, cols = np.nonzero(img)
        box = (cols.min() - 3, cols.max() + 3, rows.min() - 3, rows.max() + 3)
        ref_area, ref_c = _fine_reference(cam, gt.cO, gt.R, box)
    assert cam.name == 'fisheye' or gt.ellipse is not None
    assert area == pytest.approx(ref_area, rel=1e-3)
    assert np.linalg.norm(c - ref_c) < 0.02
    # the silhouette is centred near the image of O but not at it (projective bias)
    assert np.linalg.norm(ref_c - gt.center_uv) < 10


def test_sphere_second_moments_match_the_ellipse():
    """Pixel sums overestimate n20, n02 by 1/12 px² (digest §8.10); the rest is exact."""
    sphere = Sphere([0.0, 0.0, 0.0], 0.2)
    oTc = inv(pose_from_tu([0.25, -0.1, 1.2], [0.0, 0.0, 0.0]))
    r = _renderer('p640', PERSP, sphere)
    img = r.render_float(oTc) / 160
    gt = r.ground_truth(oTc)[0]
    ii, jj = np.indices(img.shape)
    m = img.sum()
    gu, gv = (img * jj).sum() / m, (img * ii).sum() / m
    n20 = (img * (jj - gu) ** 2).sum() / m - 1 / 12
    n11 = (img * (jj - gu) * (ii - gv)).sum() / m
    n02 = (img * (ii - gv) ** 2).sum() / m - 1 / 12
    e = gt.ellipse
    assert n20 == pytest.approx(e['n20'], rel=2e-4)
    assert n02 == pytest.approx(e['n02'], rel=2e-4)
    assert n11 == pytest.approx(e['n11'], abs=2e-3 * e['n20'])


def test_catadioptric_dead_zone_is_background():
    """Check: catadioptric dead zone is background."""
    cam = UnifiedCamera(Intrinsics(200.0, 200.0, 160.0, 120.0, 320, 240), 1.0, dead_zone_px=30)
    sphere = Sphere([0.0, 0.0, 0.0], 0.6)        # image radius 200 tan(asin(0.6)/2) = 67 px
    r = Renderer(cam, sphere, background=7)
    img = r.render(inv(make_pose(np.eye(3), [0.0, 0.0, 1.0])))
    assert img[120, 160] == 7 and img[120, 160 + 25] == 7
    assert img[120, 160 + 40] == 160
    # the visible part is the conic (2.55) minus the dead-zone disc, edges anti-aliased
    gt = r.ground_truth(inv(make_pose(np.eye(3), [0.0, 0.0, 1.0])))[0]
    area = (img.astype(float) - 7).sum() / (160 - 7)
    assert area == pytest.approx(gt.ellipse['area'] - np.pi * 30 ** 2, rel=2e-3)


# --- several objects ---------------------------------------------------------------
def test_cc_sphere_marks_are_brighter_than_the_body_and_occlusion_hides_points():
    """Check: cc sphere marks are brighter than the body and occlusion hides points."""
    cc = CCSphere(0.1)
    hidden = PointSet([[0.03, 0.02, 0.3]])         # behind the sphere, away from the marks
    r = Renderer(PERSP, Scene([cc, hidden]))
    oTc = inv(make_pose(np.eye(3), [0.0, 0.0, 1.0]))
    img = r.render(oTc)
    gt = r.ground_truth(oTc)
    uv1 = np.rint(gt[0].marks.uv[0]).astype(int)
    assert gt[0].marks.visible[0]
    assert img[uv1[1], uv1[0]] == 255
    cu = np.rint(gt[0].sphere.center_uv).astype(int)
    assert img[cu[1] - 30, cu[0]] == 160           # body away from the marks
    assert not gt[1].visible[0] and gt[1].imaged[0]
    uvh = np.rint(gt[1].uv[0]).astype(int)
    assert img[uvh[1], uvh[0]] == 160              # the dot is not drawn over the sphere


def test_line_tube_lies_on_the_projected_line():
    """Check: line tube lies on the projected line."""
    line = Line3D([0.0, 0.0, 0.0], [1.0, 0.3, 0.0], length=0.8, width=0.01)
    r = Renderer(PERSP, line)
    oTc = inv(pose_from_tu([0.0, 0.0, 2.0], [0.2, 0.1, 0.0]))
    img = r.render_float(oTc)
    gt = r.ground_truth(oTc)[0]
    a, b = gt.uv
    n = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
    ii, jj = np.indices(img.shape)
    dist = (jj - a[0]) * n[0] + (ii - a[1]) * n[1]
    w = img / 255
    assert w.sum() > 100
    assert abs((w * dist).sum() / w.sum()) < 0.05          # centred on the line
    width_px = w.sum() / np.linalg.norm(b - a)
    assert width_px == pytest.approx(500 * 0.01 / 2.0, rel=0.15)


def test_ring_lies_on_the_circle_conic():
    """Check: ring lies on the circle conic."""
    circ = Circle3D([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.3, width=0.01)
    r = Renderer(PERSP, circ)
    oTc = inv(pose_from_tu([0.1, 0.05, 1.5], [0.3, -0.2, 0.0]))
    img = r.render_float(oTc)
    gt = r.ground_truth(oTc)[0]
    e = circle_conic(gt.cO, gt.normal, gt.R)
    k = PERSP.intrinsics
    ii, jj = np.indices(img.shape)
    lit = img > 128
    x, y = (jj[lit] - k.u0) / k.fu, (ii[lit] - k.v0) / k.fv
    q = e[0] * x * x + e[1] * y * y + 2 * e[2] * x * y + 2 * e[3] * x + 2 * e[4] * y + e[5]
    gx, gy = 2 * (e[0] * x + e[2] * y + e[3]), 2 * (e[1] * y + e[2] * x + e[4])
    dist_px = np.abs(q) / np.hypot(gx, gy) * k.fu            # first-order distance to the conic
    assert lit.sum() > 500
    assert np.all(dist_px < 500 * 0.005 / 1.2 + 1.0)         # half width at ≥ 1.2 m, + 1 px
    # a filled disc: exact area and centroid of the ellipse (2.109)
    disc = Circle3D([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.3, filled=True)
    d = Renderer(PERSP, disc).render_float(oTc) / 255
    ed = Renderer(PERSP, disc).ground_truth(oTc)[0].ellipse
    cd, area = _centroid(d)
    assert area == pytest.approx(ed['area'], rel=1e-3)
    assert np.linalg.norm(cd - ed['center']) < 0.02


# --- image formation ----------------------------------------------------------------
def test_noise_is_seeded_and_reproducible():
    """Check: noise is seeded and reproducible."""
    sc = Scene([Sphere([0, 0, 0], 0.1)])
    oTc = inv(make_pose(np.eye(3), [0, 0, 1.0]))
    a = Renderer(PERSP, sc, noise_sigma=3.0, background=100, seed=42)
    b = Renderer(PERSP, sc, noise_sigma=3.0, background=100, seed=42)
    c = Renderer(PERSP, sc, noise_sigma=3.0, background=100, seed=43)
    ia, ib, ic = a.render(oTc), b.render(oTc), c.render(oTc)
    assert np.array_equal(ia, ib) and not np.array_equal(ia, ic)
    assert not np.array_equal(ia, a.render(oTc))          # a sequence, not a fixed pattern
    a.reseed(42)
    assert np.array_equal(ia, a.render(oTc))
    bg = ia[:50, :50].astype(float)
    assert bg.std() == pytest.approx(3.0, rel=0.1) and bg.mean() == pytest.approx(100, abs=0.5)


def test_blur_keeps_mass_and_centroid_and_rgb8_replicates():
    """Check: blur keeps mass and centroid and rgb8 replicates."""
    pts = PointSet([[0.0, 0.0, 0.0]])
    oTc = inv(make_pose(np.eye(3), [0.01, 0.02, 2.0]))
    sharp = Renderer(PERSP, pts).render(oTc).astype(float)
    blurred = Renderer(PERSP, pts, blur_sigma=1.5).render(oTc).astype(float)
    assert blurred.max() < sharp.max()
    cs, ms = _centroid(sharp)
    cb, mb = _centroid(blurred)
    assert mb == pytest.approx(ms, rel=0.02) and np.linalg.norm(cs - cb) < 0.05
    rgb = Renderer(PERSP, pts, encoding='rgb8').render(oTc)
    assert rgb.shape == (480, 640, 3) and np.array_equal(rgb[..., 0], sharp.astype(np.uint8))
    assert np.array_equal(rgb[..., 0], rgb[..., 2])


@pytest.mark.parametrize('kw', [{'supersample': 0}, {'supersample': 2.5}, {'background': 300},
                                {'noise_sigma': -1}, {'dot_mode': 'blob'},
                                {'encoding': 'bgr16'}, {'dot_radius_px': 0}, {'rays': 'x'}])
def test_bad_settings_raise(kw):
    """Check: bad settings raise."""
    with pytest.raises(ValueError):
        Renderer(PERSP, PointSet.square(), **kw)


def test_nothing_in_view_renders_background():
    """Check: nothing in view renders background."""
    r = Renderer(PERSP, Scene([PointSet.square(), Sphere([0, 0, 0], 0.2)]), background=5)
    img = r.render(inv(make_pose(np.eye(3), [0, 0, -3.0])))     # everything behind
    assert np.all(img == 5)


TINY = [(n, c) for n, c in CAMERAS]


@pytest.mark.parametrize('name,cam', TINY, ids=[c[0] for c in TINY])
def test_culling_and_single_ray_shortcuts_equal_brute_force_supersampling(name, cam):
    """Bounding boxes + interior/boundary classification change nothing in the image."""
    scene = Scene([CCSphere(0.12), Sphere([0.25, 0.1, 0.05], 0.05),
                   Line3D([0.0, 0.0, -0.15], [1.0, 0.4, 0.2], length=0.6, width=0.015),
                   Circle3D([0.0, 0.0, 0.0], [0.1, 0.0, 1.0], 0.2, width=0.01),
                   PointSet([[-0.2, -0.15, 0.0], [0.15, -0.2, 0.05]], radius=0.02)])
    oTc = inv(pose_from_tu([0.02, -0.03, 0.7], [np.pi - 0.4, 0.3, 0.2]))
    r = _renderer(name, cam, scene, dot_mode='sphere', supersample=3)
    img = r.render_float(oTc)
    s2 = 9
    rays, ok = r.rays.subsample(np.arange(r.height * r.width), 3)
    u = rays.reshape(-1, 3)
    best_t = np.full(len(u), np.inf)
    best_v = np.full(len(u), r.background)
    for obj in scene:
        for g in obj.primitives(oTc, r.foreground):
            for e in range(len(g)):
                with np.errstate(all='ignore'):
                    t = np.where(ok.reshape(-1), g.hit(u, np.full(len(u), e)), np.inf)
                closer = t < best_t
                best_t[closer] = t[closer]
                best_v[closer] = g.intensity[e]
    ref = best_v.reshape(-1, s2).mean(axis=1).reshape(img.shape)
    assert np.count_nonzero(ref != r.background) > 800
    assert np.abs(img - ref).max() < 1e-9


@pytest.mark.parametrize('pattern', ['grid', 'rooks'])
@pytest.mark.parametrize('s', [1, 3, 8])
def test_pinhole_subsample_fast_path_equals_the_generic_lift_bit_for_bit(pattern, s):
    from vs_ros.core.sim.render import _safe_lift, PixelRays
    cam = PerspectiveCamera(Intrinsics(512.3, 498.7, 321.4, 236.9, 640, 480))
    rays = PixelRays(cam)
    pix = np.random.default_rng(s).integers(0, 640 * 480, 500)
    fast, ok = rays.subsample(pix, s, pattern)
    # the generic path: what every other camera model takes
    i, j = np.meshgrid(np.arange(s), np.arange(s))
    if pattern == 'rooks':
        ox, oy = (i + (j + 0.5) / s) / s - 0.5, (j + (i + 0.5) / s) / s - 0.5
    else:
        ox, oy = (i + 0.5) / s - 0.5, (j + 0.5) / s - 0.5
    row, col = np.divmod(pix, 640)
    uv = np.stack([col[:, None] + ox.reshape(1, -1), row[:, None] + oy.reshape(1, -1)], -1)
    slow, slow_ok = _safe_lift(cam, uv)
    assert fast.shape == slow.shape == (500, s * s, 3)
    assert np.array_equal(ok, slow_ok) and ok.all()
    assert np.array_equal(fast, slow)
