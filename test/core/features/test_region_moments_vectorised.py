"""The vectorised spherical moments of polygons equal the loop-based ones (issue 18)."""

from pathlib import Path
import sys

from hypothesis import example, given, settings, strategies as st
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import region_moments_reference as ref  # noqa: E402, I100
from vs_ros.core.features import image_moments, moments, planar_regions  # noqa: E402
from vs_ros.core.features.base import FeatureError, SingularConfiguration  # noqa: E402
from vs_ros.core.geometry import se3  # noqa: E402
from vs_ros.core.kinds.polygon import PENTAGON  # noqa: E402

TOL = 1e-12


def _close(a, b, tol=TOL):
    """Return ``|a − b| <= tol·max(1, |a|)`` for the whole array."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(1.0, float(np.abs(a).max()))
    return float(np.abs(a - b).max()) <= tol * scale


def _polygon(rng, n_vertices: int, convex: bool) -> np.ndarray:
    """Return a random star-shaped polygon in the plane z = 0 (object frame), radius ~0.1 m."""
    ang = np.sort(rng.uniform(0, 2 * np.pi, n_vertices))
    ang += np.linspace(0, 0.2, n_vertices)            # no two vertices at one angle
    rad = np.full(n_vertices, 0.1) if convex else rng.uniform(0.03, 0.12, n_vertices)
    return np.c_[rad * np.cos(ang), rad * np.sin(ang), np.zeros(n_vertices)]


def _pose(rng):
    return se3.pose_from_tu([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.35, 1.2)],
                            rng.uniform(-0.5, 0.5, 3))


def _case(seed: int, n_vertices: int, convex: bool):
    """Return ``(rng, polygon (object frame), cTo, camera-frame vertices)`` of one example."""
    rng = np.random.default_rng(seed)
    poly = _polygon(rng, n_vertices, convex)
    cTo = _pose(rng)
    return rng, poly, cTo, poly @ cTo[:3, :3].T + cTo[:3, 3]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), n_vertices=st.integers(3, 9), convex=st.booleans())
def test_polygon_features_and_L_equal_the_loop_based_implementation(seed, n_vertices, convex):
    rng, _, _, cP = _case(seed, n_vertices, convex)
    m_ref = ref.polygon_spherical_moments(cP, 5)
    m_new = planar_regions.polygon_spherical_moments(cP, 5)
    assert list(m_ref) == list(m_new)
    assert _close([m_ref[e] for e in m_ref], [m_new[e] for e in m_ref])
    n = planar_regions.polygon_plane(cP)
    assert _close(ref.polygon_plane(cP), n)
    f_ref = ref.PlanarRegionSphericalMoments()
    f_new = planar_regions.PlanarRegionSphericalMoments()
    try:
        s_ref = f_ref.from_moments(m_ref)
        L_ref = f_ref.interaction_matrix(s_ref, (m_ref, n))
    except SingularConfiguration:
        with pytest.raises(SingularConfiguration):
            s_new = f_new.from_moments(m_ref)
            f_new.interaction_matrix(s_new, (m_ref, n))
        return
    s_new = f_new.from_moments(m_ref)
    L_new = f_new.interaction_matrix(s_ref, (m_ref, n))
    # the same moments in: the same s and L to 1e-12 of each row's largest entry
    assert _rows_close(s_ref[:, None], s_new[:, None])
    assert _rows_close(L_ref, L_new)
    # the whole path, moments included: the moments differ by rounding (one matrix product
    # per chunk of nodes instead of one dot per moment), which the centred-moment rows (r2,
    # r3) amplify; so both are judged against exactly summed moments, within 1e-12 of the
    # row plus 10x the change that a 1e-14 rounding of the moments makes
    s_x, L_x, ds, dL = _exact_and_sensitivity(cP, n, f_ref, rng)
    s2 = f_new.from_moments(m_new)
    L2 = f_new.interaction_matrix(s2, (m_new, n))
    for s_, L_ in ((s_ref, L_ref), (s2, L2)):
        assert (np.abs(s_ - s_x) <= TOL * np.abs(s_x) + 10 * ds).all()
        assert (np.abs(L_ - L_x) <= TOL * np.abs(L_x).max(axis=1, keepdims=True)
                + 10 * dL.max(axis=1, keepdims=True)).all()


def _rows_close(a, b, tol=TOL) -> bool:
    """Each row of ``b`` within ``tol`` times the largest entry of that row of ``a``."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return bool((np.abs(a - b) <= tol * np.abs(a).max(axis=1, keepdims=True)).all())


def _exact_and_sensitivity(cP, n, f_ref, rng):
    """
    Return ``(s, L)`` from exactly summed moments and how much rounding of the sums moves them.

    Same quadrature nodes and weights as the reference; every moment is the
    correctly rounded sum of its terms (``math.fsum``).  The sensitivity is the
    change of ``s`` and ``L`` when every moment moves by a relative 1e-14 (about 45
    ulps, the rounding of a few-hundred-term sum in any order), largest of 4 draws:
    the centred-moment rows (r2, r3) amplify it, in the reference as here.
    """
    import math
    o, e1, e2, uv = ref.polygon_in_plane(cP)
    h = abs(float(np.cross(e1, e2) @ o))
    pts, w = ref.polygon_quadrature(uv, 16)
    P = o + pts[:, :1] * e1 + pts[:, 1:] * e2
    r = np.linalg.norm(P, axis=1)
    ps, wt = P / r[:, None], w * h / r ** 3
    pw = [np.ones_like(ps)]
    for _ in range(5):
        pw.append(pw[-1] * ps)
    m = {e: math.fsum(wt * pw[e[0]][:, 0] * pw[e[1]][:, 1] * pw[e[2]][:, 2])
         for e in ref.moment_exponents(5)}
    s = f_ref.from_moments(m)
    L = f_ref.interaction_matrix(s, (m, n))
    ds, dL = np.zeros_like(s), np.zeros_like(L)
    for _ in range(4):
        mp = {e: v * (1.0 + 1e-14 * rng.standard_normal()) for e, v in m.items()}
        sp = f_ref.from_moments(mp)
        ds = np.maximum(ds, np.abs(sp - s))
        dL = np.maximum(dL, np.abs(f_ref.interaction_matrix(sp, (mp, n)) - L))
    return s, L, ds, dL


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), order=st.integers(0, 4),
       kind=st.sampled_from([moments.REGION, moments.CLOUD]), n_samples=st.integers(1, 60))
def test_moment_rows_equal_the_per_moment_formula(seed, order, kind, n_samples):
    rng = np.random.default_rng(seed)
    ps = rng.normal(size=(n_samples, 3))
    ps /= np.linalg.norm(ps, axis=1, keepdims=True)
    w = rng.uniform(0.0, 1.0, n_samples) + 1e-3
    m_ref = ref.spherical_moments(ps, w, order + 2)
    m_new = moments.spherical_moments(ps, w, order + 2)
    assert list(m_ref) == list(m_new)
    assert _close([m_ref[e] for e in m_ref], [m_new[e] for e in m_ref])
    n = rng.normal(size=3)
    L_ref = ref.moments_interaction(m_ref, n, kind, order)
    L_new = moments.moments_interaction(m_ref, n, kind, order)
    assert list(L_ref) == list(L_new)
    for e in L_ref:
        # exact on any IEEE-754 CPU: the same elementwise products and sums, in the same
        # order (no reduction, no BLAS), each correctly rounded
        assert np.array_equal(L_ref[e], L_new[e]), e
        assert _close(L_ref[e], moments.moment_interaction_matrix(m_ref, e, n, kind))


def test_quadrature_is_the_loop_based_one():
    rng = np.random.default_rng(4)
    for nv in (3, 5, 8):
        V = rng.normal(size=(nv, 2))
        for n in (2, 6, 16):
            p0, w0 = ref.polygon_quadrature(V, n)
            p1, w1 = image_moments.polygon_quadrature(V, n)
            assert np.array_equal(p0, p1) and np.array_equal(w0, w1)


def test_the_pentagon_of_the_scenarios_too():
    cP = np.asarray(PENTAGON, dtype=float).reshape(-1, 3)
    cTo = se3.pose_from_tu([0.03, -0.02, 0.55], [0.1, -0.05, 0.2])
    cP = cP @ cTo[:3, :3].T + cTo[:3, 3]
    m0, m1 = ref.polygon_spherical_moments(cP, 5), planar_regions.polygon_spherical_moments(cP, 5)
    n = ref.polygon_plane(cP)
    f0, f1 = ref.PlanarRegionSphericalMoments(), planar_regions.PlanarRegionSphericalMoments()
    assert _close([m0[e] for e in m0], [m1[e] for e in m0])
    s0, s1 = f0.from_moments(m0), f1.from_moments(m0)
    assert _rows_close(s0[:, None], s1[:, None])
    assert _rows_close(f0.interaction_matrix(s0, (m0, n)), f1.interaction_matrix(s1, (m0, n)))
    # the whole path on the scenarios' pentagon (well conditioned): to 1e-12 as well
    s2 = f1.from_moments(m1)
    assert _rows_close(s0[:, None], s2[:, None], 1e-11)
    assert _close(f0.interaction_matrix(s0, (m0, n)), f1.interaction_matrix(s2, (m1, n)))


def test_missing_moments_and_bad_planes_raise_as_before():
    rng = np.random.default_rng(5)
    ps = rng.normal(size=(10, 3))
    ps /= np.linalg.norm(ps, axis=1, keepdims=True)
    m3 = moments.spherical_moments(ps, None, 3)
    for impl in (ref, moments):
        with pytest.raises(FeatureError, match='needed but missing'):
            impl.moments_interaction(m3, [0, 0, 1], moments.REGION, 2)
        with pytest.raises(FeatureError):
            impl.moments_interaction(moments.spherical_moments(ps, None, 4), [0, np.nan, 1])
    f = planar_regions.PlanarRegionSphericalMoments()
    with pytest.raises(FeatureError):
        f.interaction_matrix(None, (m3, [0, 0, 1]))       # needs order 5
    with pytest.raises(FeatureError):
        f.from_moments(moments.spherical_moments(ps, None, 2))
    with pytest.raises(FeatureError):
        planar_regions.polygon_spherical_moments(np.zeros((3, 3)))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), n_vertices=st.integers(3, 9), convex=st.booleans())
@example(seed=1523, n_vertices=3, convex=False)     # a sliver triangle
def test_rigid_polygon_moments_equal_those_of_the_moved_vertices(seed, n_vertices, convex):
    """The quadrature built once in the object frame, moved by the pose: same moments, plane."""
    _, poly, cTo, cP = _case(seed, n_vertices, convex)
    rigid = planar_regions.RigidPolygonMoments(poly)
    m_ref, m = ref.polygon_spherical_moments(cP, 5), rigid.moments(cTo, 5)
    assert list(m_ref) == list(m)
    assert _close([m_ref[e] for e in m_ref], [m[e] for e in m_ref])
    # the plane n·P = 1 of the pose (object z axis ν, through t): n = ν/(ν·t), exactly; the
    # reference fits it to the vertices by least squares, ill-conditioned for a sliver
    # (seed 1523: a thin triangle, 1.9e-12 off), hence its looser tolerance
    nu = cTo[:3, 2]
    exact = nu / (nu @ cTo[:3, 3])
    assert _close(exact, rigid.plane(cTo))
    assert _close(exact, ref.polygon_plane(cP), tol=1e-9)
    assert np.allclose(rigid.plane(cTo) @ cP.T, 1.0, rtol=0, atol=1e-12)


def test_rigid_polygon_moments_of_the_pentagon_and_a_camera_in_its_plane():
    poly = np.asarray(PENTAGON, dtype=float).reshape(-1, 3)
    rigid = planar_regions.RigidPolygonMoments(poly)
    cTo = se3.pose_from_tu([0.03, -0.02, 0.55], [0.1, -0.05, 0.2])
    cP = poly @ cTo[:3, :3].T + cTo[:3, 3]
    m0, m1 = ref.polygon_spherical_moments(cP, 5), rigid.moments(cTo)
    assert _close([m0[e] for e in m0], [m1[e] for e in m0])
    # the camera in the polygon's plane (z = 0 of the object): no image, no plane
    edge_on = se3.pose_from_tu([0.0, 0.0, 0.0], [0.0, np.pi / 2, 0.0])
    edge_on[:3, 3] = -edge_on[:3, :3] @ np.array([0.5, 0.0, 0.0])   # centre (0.5, 0, 0)_o
    with pytest.raises(SingularConfiguration):
        rigid.moments(edge_on)
    with pytest.raises(SingularConfiguration):
        rigid.plane(edge_on)
    with pytest.raises(FeatureError):
        planar_regions.RigidPolygonMoments(np.zeros((3, 3)))
