"""Classical image moments and the translation invariants of thesis §2.4.3 (2.85–2.93)."""

import os
import sys

import numpy as np
import pytest

from vs_ros.core.features.base import FeatureError
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.features.image_moments import (
    affine_invariant, affine_invariant_interaction_matrix, AffineMomentInvariant,
    central_image_moments, central_moment_interaction_matrix, central_moments_interaction,
    central_moments_interaction_chain, CLOUD, image_moment_exponents,
    image_moment_interaction_matrix, image_moments, image_moments_interaction,
    planar_polygon_moments, plane_parameters, polygon_quadrature, REGION,
    scale_translation_invariant, scale_translation_invariant_interaction_matrix)
from vs_ros.core.geometry.se3 import exp_se3, inv, make_pose

sys.path.insert(0, os.path.dirname(__file__))
from fd_helpers_b import N_POSES, random_rotation  # noqa: E402, I100

#: an asymmetric convex pentagon in the object plane z = 0 (m): non-zero 3rd-order moments
POLY = np.array([[-.10, -.08, 0.], [.12, -.10, 0.], [.15, .05, 0.], [.02, .14, 0.],
                 [-.09, .07, 0.]])
#: thesis Table 3.1 coplanar asymmetric set, as a planar cloud (z = 0.3 in the object frame)
CA = np.array([(-.1, .1, .3), (.05, .08, .3), (.35, -.45, .3), (-.01, -.25, .3)])
RTOL = 1e-6


def in_camera(oTc, P):
    """Object-frame points seen from the camera pose ``oTc``."""
    cTo = inv(oTc)
    return P @ cTo[:3, :3].T + cTo[:3, 3]


def polygon_poses(rng, n=N_POSES, max_tilt=1.1):
    """Camera poses ``oTc`` seeing the whole pentagon, not edge-on, its image well inside."""
    out = []
    while len(out) < n:
        cTo = make_pose(random_rotation(rng, max_tilt),
                        [rng.uniform(-.3, .3), rng.uniform(-.3, .3), rng.uniform(.5, 1.5)])
        cP = POLY @ cTo[:3, :3].T + cTo[:3, 3]
        if cP[:, 2].min() < 0.2 or abs(cTo[:3, 2] @ cTo[:3, 3]) < 0.2 * cTo[2, 3]:
            continue
        out.append(inv(cTo))
    return out


def centred(cP, order):
    """Centred moments of the polygon's image, summed about the centroid (no cancellation)."""
    pts, w = polygon_quadrature(cP[:, :2] / cP[:, 2:3], n=6)
    g = w @ pts / w.sum()
    return image_moments(pts - g, w, order)


def pick(m, exps):
    """Moments ``exps`` of the dict ``m`` as a vector."""
    return np.array([m[e] for e in exps])


def assert_rows(L, Lfd, rtol=RTOL, what=''):
    """``L`` matches the finite-difference rows, relative to the row's largest entry."""
    L, Lfd = np.atleast_2d(L), np.atleast_2d(Lfd)
    scale = np.abs(Lfd).max(axis=1, keepdims=True) + 1e-300
    err = np.abs(L - Lfd) / scale
    assert err.max() <= rtol, f'{what}: relative error {err.max():.2e}\nL={L}\nFD={Lfd}'


# --------------------------------------------------------------------------- values
def test_polygon_quadrature_is_exact_for_a_triangle():
    tri = np.array([[0., 0.], [2., 0.], [0., 1.]])
    for V in (tri, tri[::-1]):                   # either orientation
        m = image_moments(*polygon_quadrature(V), order=4)
        assert m[(0, 0)] == pytest.approx(1.0)
        # ∬ x^i y^j over the triangle x/2 + y <= 1 = 2^(i+1) i! j! / (i+j+2)!
        assert m[(2, 1)] == pytest.approx(8 * 2 * 1 / 120)
        assert m[(0, 4)] == pytest.approx(2 * 24 / 720)


def test_central_moments_binomial_matches_direct_sum():
    rng = np.random.default_rng(1)
    xy, w = rng.normal(size=(40, 2)) + [0.3, -0.2], rng.uniform(0.1, 1, 40)
    m = image_moments(xy, w, 4)
    g = w @ xy / w.sum()
    direct = image_moments(xy - g, w, 4)
    for e in image_moment_exponents(4):
        assert central_image_moments(m)[e] == pytest.approx(direct[e], abs=1e-12)


def test_plane_parameters_and_errors():
    cP = in_camera(inv(make_pose(np.eye(3), [0, 0, 1.0])), POLY)
    np.testing.assert_allclose(plane_parameters(cP), [0, 0, 1.0], atol=1e-12)
    with pytest.raises(FeatureError):
        plane_parameters(cP + [[0, 0, .1], [0] * 3, [0] * 3, [0] * 3, [0] * 3])
    with pytest.raises(FeatureError):
        image_moment_interaction_matrix({(0, 0): 1.0}, (0, 0), [0, 0, 1], kind='blob')
    with pytest.raises(FeatureError):
        image_moment_interaction_matrix({(0, 0): 1.0}, (1, 0), [0, 0, 1])   # needs order 2


# --------------------------------------------------------------------------- raw moments
def test_raw_region_moments_interaction_matches_fd():
    rng = np.random.default_rng(2)
    for oTc in polygon_poses(rng):
        cP = in_camera(oTc, POLY)
        m = planar_polygon_moments(cP, 4)
        Lm = image_moments_interaction(m, plane_parameters(cP), REGION, 3)
        exps = image_moment_exponents(3)
        Lfd = numeric_interaction_matrix(
            lambda T: pick(planar_polygon_moments(in_camera(T, POLY), 3), exps), oTc)
        assert_rows(np.stack([Lm[e] for e in exps]), Lfd, what='raw region')


def test_raw_cloud_moments_interaction_matches_fd():
    rng = np.random.default_rng(3)
    exps = image_moment_exponents(3)

    def cloud(T):
        cP = in_camera(T, CA)
        return image_moments(cP[:, :2] / cP[:, 2:3], None, 4)
    for _ in range(N_POSES):
        oTc = inv(make_pose(random_rotation(rng, 0.5), rng.uniform(-.1, .1, 3)))
        cP = in_camera(oTc, CA)
        m = cloud(oTc)
        Lm = image_moments_interaction(m, plane_parameters(cP), CLOUD, 3)
        Lfd = numeric_interaction_matrix(lambda T: pick(cloud(T), exps), oTc)
        assert_rows(np.stack([Lm[e] for e in exps]), Lfd, what='raw cloud')
        ch = central_moments_interaction_chain(m, Lm, 3)
        Lfd = numeric_interaction_matrix(
            lambda T: pick(central_image_moments(cloud(T)), exps[3:]), oTc)
        assert_rows(np.stack([ch[e] for e in exps[3:]]), Lfd, what='centred cloud')


# --------------------------------------------------------------------------- (2.91)
@pytest.mark.parametrize('order', (2, 3))
def test_centred_moments_2_91_matches_fd(order):
    """(2.91) as printed (the 4n_kl ω terms included) against central differences."""
    rng = np.random.default_rng(10 + order)
    exps = [e for e in image_moment_exponents(order) if sum(e) == order]
    for oTc in polygon_poses(rng):
        cP = in_camera(oTc, POLY)
        m = planar_polygon_moments(cP, order + 1)
        n = plane_parameters(cP)
        L = np.stack([central_moment_interaction_matrix(m, e, n) for e in exps])
        Lfd = numeric_interaction_matrix(
            lambda T: pick(centred(in_camera(T, POLY), order), exps), oTc)
        assert_rows(L, Lfd, rtol=1e-6, what=f'mu order {order}')


def test_2_91_equals_the_chain_rule_through_raw_moments():
    rng = np.random.default_rng(20)
    for oTc in polygon_poses(rng, n=10):
        cP = in_camera(oTc, POLY)
        m = planar_polygon_moments(cP, 5)
        n = plane_parameters(cP)
        cf = central_moments_interaction(m, n, 4)
        ch = central_moments_interaction_chain(m, image_moments_interaction(m, n, REGION, 4), 4)
        for e in image_moment_exponents(4):
            np.testing.assert_allclose(cf[e], ch[e], rtol=0, atol=1e-12 * np.abs(cf[(0, 0)]).max())


def test_parallel_plane_centred_moments_are_xy_translation_invariant():
    """(2.86)–(2.90): plane ∥ image ⇒ μ_ij unchanged by x–y translations; v_x, v_y rows zero."""
    rng = np.random.default_rng(21)
    for _ in range(10):
        cTo = exp_se3(np.r_[0, 0, 0, 0, 0, rng.uniform(-np.pi, np.pi)])
        cTo[:3, 3] = [rng.uniform(-.2, .2), rng.uniform(-.2, .2), rng.uniform(.5, 1.5)]
        oTc = inv(cTo)
        cP = in_camera(oTc, POLY)
        n = plane_parameters(cP)
        m = planar_polygon_moments(cP, 4)
        mu0 = central_image_moments(m)
        for e, L in central_moments_interaction(m, n, 3).items():
            assert np.abs(L[:2]).max() <= 1e-14
        moved = central_image_moments(planar_polygon_moments(
            in_camera(oTc @ exp_se3([.07, -.05, 0, 0, 0, 0]), POLY), 4))
        for e in image_moment_exponents(3):
            assert moved[e] == pytest.approx(mu0[e], rel=1e-9, abs=1e-14)
    # the same for a coplanar cloud (thesis Table 2.4's setting, perspective instead)
    base = CA + [0, 0, .25]
    mu = [central_image_moments(image_moments((base + t)[:, :2] / (base + t)[:, 2:3], None, 2))
          for t in ([0, 0, 0], [.1, 0, 0], [0, .14, 0])]
    for e in ((2, 0), (1, 1), (0, 2)):
        assert mu[1][e] == pytest.approx(mu[0][e]) and mu[2][e] == pytest.approx(mu[0][e])


def test_tilted_plane_breaks_xy_invariance():
    oTc = inv(make_pose(exp_se3([0, 0, 0, 0.5, 0.3, 0])[:3, :3], [0.05, 0, 1.0]))
    cP = in_camera(oTc, POLY)
    L = central_moment_interaction_matrix(planar_polygon_moments(cP, 3), (2, 0),
                                          plane_parameters(cP))
    assert np.abs(L[:2]).max() > 1e-3 * np.abs(L).max()


def test_scale_translation_invariant_parallel_and_tilted():
    """Tahri's ratio: zero v block iff the plane is parallel to the image (thesis after 2.91)."""
    rng = np.random.default_rng(22)
    for k, oTc in enumerate(polygon_poses(rng, n=N_POSES, max_tilt=0.8)):
        if k % 5 == 0:                           # every 5th pose: plane parallel to the image
            cTo = inv(oTc)
            cTo[:3, :3] = exp_se3(np.r_[0, 0, 0, 0, 0, rng.uniform(-3, 3)])[:3, :3]
            oTc = inv(cTo)
        cP = in_camera(oTc, POLY)
        n = plane_parameters(cP)
        m = planar_polygon_moments(cP, 3)
        L = scale_translation_invariant_interaction_matrix(m, central_moments_interaction(m, n))
        Lfd = numeric_interaction_matrix(
            lambda T: np.array([scale_translation_invariant(centred(in_camera(T, POLY), 2))]),
            oTc)
        assert_rows(L, Lfd, rtol=1e-6, what='scale-translation invariant')
        if k % 5 == 0:
            assert np.abs(L[:3]).max() <= 1e-12 * np.abs(L).max()
            s0 = scale_translation_invariant(m)
            for xi in ([.1, -.05, 0, 0, 0, 0], [0, 0, .3, 0, 0, 0]):
                moved = planar_polygon_moments(in_camera(oTc @ exp_se3(xi), POLY), 2)
                assert scale_translation_invariant(moved) == pytest.approx(s0, rel=1e-9)
        elif np.linalg.norm(n[:2]) > 0.3 * abs(n[2]):
            assert np.abs(L[:3]).max() > 1e-6 * np.abs(L).max()


# --------------------------------------------------------------------------- (2.92)-(2.93)
def test_affine_invariant_2_93_matches_fd_any_plane_orientation():
    """L_s = [0 0 s_vz s_ωx s_ωy 0] whatever the plane orientation; closed form = FD."""
    rng = np.random.default_rng(30)
    f = AffineMomentInvariant()
    for oTc in polygon_poses(rng):
        cP = in_camera(oTc, POLY)
        m = planar_polygon_moments(cP, 3)
        n = plane_parameters(cP)
        s = f.from_geometry(cP)
        assert s[0] == pytest.approx(affine_invariant(m), rel=1e-12)
        L = f.interaction_matrix(s, (m, n))
        assert L.shape == (1, 6)
        Lfd = numeric_interaction_matrix(
            lambda T: np.array([affine_invariant(centred(in_camera(T, POLY), 2))]), oTc)
        assert_rows(L, Lfd, rtol=1e-6, what='affine invariant')
        scale = np.abs(L).max()
        assert np.abs(L[0, [0, 1, 5]]).max() <= 1e-9 * scale      # rounding only
        assert np.abs(Lfd[0, [0, 1, 5]]).max() <= 1e-6 * scale
        # finite motions: x–y translations and rotation about z leave s unchanged
        for xi in ([.08, 0, 0, 0, 0, 0], [0, -.06, 0, 0, 0, 0], [0, 0, 0, 0, 0, .7]):
            moved = f.from_geometry(in_camera(oTc @ exp_se3(xi), POLY))
            assert moved[0] == pytest.approx(s[0], rel=1e-9)


def test_affine_invariant_rejects_bad_estimates():
    with pytest.raises(FeatureError):
        AffineMomentInvariant().interaction_matrix(np.zeros(1), None)
    assert affine_invariant_interaction_matrix(
        planar_polygon_moments(in_camera(np.eye(4) @ inv(make_pose(np.eye(3), [0, 0, 1])),
                                         POLY), 3), [0, 0, 1.0]).shape == (6,)
