"""Tests of scene objects and their analytic ground truth."""

from hypothesis import assume, given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera
from vs_ros.core.geometry.se3 import inv, make_pose, pose_from_tu
from vs_ros.core.sim.scene import (
    CCSphere, Circle3D, circle_conic, conic_ellipse, Line3D, PointSet, Scene, SpecialSphere,
    Sphere, sphere_conic)

CAM = PerspectiveCamera(Intrinsics(500.0, 500.0, 0.0, 0.0, 640, 480))
coord = st.floats(-0.3, 0.3)


def _conic_value(e, m):
    x, y = m[..., 0], m[..., 1]
    return e[0] * x * x + e[1] * y * y + 2 * e[2] * x * y + 2 * e[3] * x + 2 * e[4] * y + e[5]


def _sphere_rim(cO, R, n=32):
    """Points of the limb circle (tangent points of the viewing cone) of a sphere."""
    d = np.linalg.norm(cO)
    a = cO / d
    e1 = np.cross(a, [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    s = R / d
    c = np.sqrt(1 - s * s)
    return c * a + s * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2)


def test_square_is_the_papers_one_metre_square_in_documented_order():
    """Check: square is the papers one metre square in documented order."""
    sq = PointSet.square()
    assert np.allclose(sq.points_o, [[-.5, .5, 0], [.5, .5, 0], [.5, -.5, 0], [-.5, -.5, 0]])
    # L §3.2: at θd = (0,0,0,0,0,3), f = 500, corners at ±83.3 px around (0, 0)
    cTo = make_pose(np.eye(3), [0, 0, 3.0])
    uv = CAM.project(sq.points_in_camera(inv(cTo)))
    assert np.allclose(np.abs(uv), 500 * 0.5 / 3)
    assert np.allclose(np.sign(uv), [[-1, 1], [1, 1], [1, -1], [-1, -1]])


def test_table_3_1_sets():
    """Check: table 3 1 sets."""
    assert np.allclose(PointSet.ca().points_o[2], [0.35, -0.45, 0.30])
    assert np.allclose(PointSet.na().points_o[:, 2], [0.15, 0.20, 0.25, 0.30])
    assert np.allclose(PointSet.ns().points_o[:, :2], PointSet.cs().points_o[:, :2])
    assert np.allclose(PointSet.table_3_1('cs').points_o, PointSet.cs().points_o)
    with pytest.raises(ValueError):
        PointSet.table_3_1('XX')


def test_points_in_camera_applies_the_inverse_camera_pose():
    """Check: points in camera applies the inverse camera pose."""
    oTc = pose_from_tu([0.1, 0.2, -2.0], [0.0, 0.3, 0.0])
    P = PointSet([[0.3, -0.1, 0.4]])
    cP = P.points_in_camera(oTc)[0]
    assert np.allclose(oTc @ np.r_[cP, 1.0], [0.3, -0.1, 0.4, 1.0])


@pytest.mark.parametrize('bad', [np.zeros((3,)), np.zeros((2, 2)), [[0, 0, np.nan]], []])
def test_pointset_rejects_bad_input(bad):
    """Check: pointset rejects bad input."""
    with pytest.raises(ValueError):
        PointSet(bad)


@settings(max_examples=30, deadline=None)
@given(coord, coord, st.floats(0.8, 3.0), st.floats(0.05, 0.3))
def test_sphere_truth_and_conic_2_41_2_42(Ox, Oy, Oz, R):
    """Check: sphere truth and conic 2 41 2 42."""
    oTc = inv(make_pose(np.eye(3), [Ox, Oy, Oz]))
    g = Sphere([0, 0, 0], R).ground_truth(CAM, oTc)
    cO = np.array([Ox, Oy, Oz])
    assert np.allclose(g.cO, cO)
    assert g.r == pytest.approx(R / np.linalg.norm(cO))                 # 2.47
    assert np.allclose(g.o_s, cO / np.linalg.norm(cO))
    assert np.allclose(g.s_n1, cO / R)                                   # 2.52
    e = sphere_conic(cO, R, 0.0)
    # (2.41) coefficients, equal to (2.55) at ξ = 0 up to the sign
    e241 = np.array([R * R - Oy * Oy - Oz * Oz, R * R - Ox * Ox - Oz * Oz, Ox * Oy, Ox * Oz,
                     Oy * Oz, R * R - Ox * Ox - Oy * Oy])
    assert np.allclose(e, -e241)
    rim = _sphere_rim(cO, R)
    m = rim[:, :2] / rim[:, 2:]
    assert np.allclose(_conic_value(e, m) / np.abs(e).max(), 0, atol=1e-10)
    ell = conic_ellipse(e)
    gx = -Ox * Oz / (R * R - Oz * Oz)                                    # 2.42
    gy = -Oy * Oz / (R * R - Oz * Oz)
    s3 = -(2 * (R * R - Oz * Oz) - Ox * Ox - Oy * Oy) * R * R / (2 * (R * R - Oz * Oz) ** 2)
    assert np.allclose(ell['center'], [gx, gy])
    assert 2 * (ell['n20'] + ell['n02']) == pytest.approx(s3, rel=1e-9)
    # C.1 with the digest's fix: 4n11 = O_x O_y R²/(R² − O_z²)²
    assert 4 * ell['n11'] == pytest.approx(Ox * Oy * R * R / (R * R - Oz * Oz) ** 2, abs=1e-12)
    assert np.allclose(g.ellipse['center'], 500 * np.array([gx, gy]))


@pytest.mark.parametrize('xi', [0.3, 0.8, 1.0])
def test_unified_sphere_conic_2_55_passes_through_the_limb(xi):
    """Check: unified sphere conic 2 55 passes through the limb."""
    cO = np.array([0.4, -0.3, 0.9])
    e = sphere_conic(cO, 0.2, xi)
    rim = _sphere_rim(cO, 0.2)
    m = rim[:, :2] / (rim[:, 2:] + xi)
    assert np.allclose(_conic_value(e, m) / np.abs(e).max(), 0, atol=1e-10)
    # a point off the limb is not on the conic
    off = _sphere_rim(cO, 0.25)
    assert np.all(np.abs(_conic_value(e, off[:, :2] / (off[:, 2:] + xi))) > 1e-6)


def test_unified_ground_truth_has_the_ellipse():
    """Check: unified ground truth has the ellipse."""
    cam = UnifiedCamera(Intrinsics(300, 300, 320, 240), 0.8)
    g = Sphere([0.1, 0, 1.0], 0.2).ground_truth(cam, np.eye(4))
    assert g.ellipse is not None and g.ellipse['area'] > 0


def test_circle_conic_2_109_with_the_fixed_e5():
    """Check: circle conic 2 109 with the fixed e5."""
    cO = np.array([0.2, -0.1, 1.5])
    n = np.array([0.3, -0.2, 1.0])
    n /= np.linalg.norm(n)
    R = 0.3
    e = circle_conic(cO, n, R)
    e1 = np.cross(n, [1.0, 0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    t = np.linspace(0, 2 * np.pi, 40)
    P = cO + R * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2)
    m = P[:, :2] / P[:, 2:]
    assert np.allclose(_conic_value(e, m) / np.abs(e).max(), 0, atol=1e-10)
    circ = Circle3D([0, 0, 0], [0, 0, 1], 0.3, filled=True)
    oTc = inv(make_pose(np.eye(3), [0.0, 0.0, 2.0]))
    g = circ.ground_truth(CAM, oTc)
    assert g.ellipse['area'] == pytest.approx(np.pi * (500 * 0.3 / 2) ** 2)


def _recover_cRo(o_s, r, p1, p2, cc: bool):
    """Thesis 3.13 (CC sphere) / 3.16 (special sphere), with cos φ = o_sᵀ p (digest §4.4)."""
    def k(p):
        c = o_s @ p
        return (c - np.sqrt(r * r - (1 - c * c))) / r
    r3 = o_s / r - k(p1) * p1
    if cc:
        v1 = p1
        v2 = (np.eye(3) - np.outer(v1, v1)) @ (p2 - p1)
        v2 /= np.linalg.norm(v2)
        r2 = v2 - (r3 @ v2) / (r3 @ v1) * v1
    else:
        a = k(p1) * p1 - k(p2) * p2
        r2 = a - (a @ r3) * r3
    r2 /= np.linalg.norm(r2)
    return np.column_stack([np.cross(r2, r3), r2, r3])


@pytest.mark.parametrize('cls', [CCSphere, SpecialSphere])
@settings(max_examples=20, deadline=None)
@given(tu=st.tuples(coord, coord, coord), t=st.tuples(coord, coord, st.floats(0.6, 1.5)))
def test_marked_sphere_frame_matches_the_thesis_pose_recovery(cls, tu, t):
    """Check: marked sphere frame matches the thesis pose recovery."""
    obj = cls(0.1)
    # object in front of the camera; P1 = (0, 0, -R) roughly faces the camera
    cTo = pose_from_tu(t, tu)
    oTc = inv(cTo)
    g = obj.ground_truth(CAM, oTc)
    assert np.allclose(g.cRo, cTo[:3, :3])
    p = g.marks.p_s
    assert np.all(g.marks.imaged)
    # the near-side root of G.3 needs visible marks; G.3 is ill-conditioned at the limb
    P, O = g.marks.cP, g.sphere.cO  # noqa: E741
    assume(np.all(g.marks.imaged))
    assume(((P[0] - O) @ P[0]) / (0.1 * np.linalg.norm(P[0])) < -0.05)
    if cls is SpecialSphere:
        assume(((P[1] - O) @ P[1]) / (0.1 * np.linalg.norm(P[1])) < -0.05)
    rec = _recover_cRo(g.sphere.o_s, g.sphere.r, p[0], p[1], cls is CCSphere)
    assert np.allclose(rec, g.cRo, atol=1e-8)
    # the marks of the model: P1 on the surface, P3 on the tangent, P2 on the surface
    d = np.linalg.norm(g.marks.cP - g.sphere.cO, axis=1)
    assert d[0] == pytest.approx(0.1)
    if cls is CCSphere:
        assert (g.marks.cP[1] - g.marks.cP[0]) @ (g.marks.cP[0] - g.sphere.cO) == \
            pytest.approx(0, abs=1e-12)
    else:
        assert d[1] == pytest.approx(0.1)


def test_marks_on_the_far_side_are_not_visible():
    """Check: marks on the far side are not visible."""
    obj = CCSphere(0.1)
    g = obj.ground_truth(CAM, inv(make_pose(np.eye(3), [0, 0, 1.0])))    # P1 faces us
    assert g.marks.visible[0]
    g = obj.ground_truth(CAM, inv(pose_from_tu([0, 0, 1.0], [np.pi, 0, 0])))
    assert not g.marks.visible[0] and not g.marks.visible[1]


def test_line_truth():
    """Check: line truth."""
    line = Line3D([0, 0, 0], [1, 0, 0], length=2.0)
    g = line.ground_truth(CAM, inv(make_pose(np.eye(3), [0, 0.1, 2.0])))
    assert np.allclose(g.cP0, [-1, 0.1, 2.0]) and np.allclose(g.u, [1, 0, 0])
    assert np.allclose(g.normal @ g.cP0, 0) and np.allclose(g.normal @ g.u, 0)
    with pytest.raises(ValueError):
        Line3D([0, 0, 0], [0, 0, 0])


def test_scene_container():
    """Check: scene container."""
    sc = Scene([PointSet.square()])
    assert sc.add(Sphere([0, 0, 0], 0.1)) == 1 and len(sc) == 2
    with pytest.raises(ValueError):
        sc.add(object())
    with pytest.raises(ValueError):
        Sphere([0, 0, 0], -1)
    with pytest.raises(ValueError):
        Sphere([0, 0, 0], 1.0).ground_truth(CAM, np.eye(4))     # camera inside
