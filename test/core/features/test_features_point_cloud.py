"""Decoupled point-cloud vector (r, d_a, d_b, ζ) of thesis §3.2 and its matrix (3.4)."""

import os
import sys

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import fd_helpers_a as H  # noqa: E402, I100

from vs_ros.core.features.base import FeatureError, SingularConfiguration  # noqa: E402
from vs_ros.core.features.point_cloud import PointCloudDecoupled  # noqa: E402
from vs_ros.core.features.points import (  # noqa: E402
    distance_from_depth_guess, estimated_points, spherical_projection)
from vs_ros.core.geometry.se3 import exp_se3, exp_so3, inv, pose_error, pose_from_tu  # noqa: E402

N_POSES = 50
CAMS = H.cameras()
# thesis Table 3.1 (object frame, metres)
CS = np.array([(-.1, .1, .3), (.1, .1, .3), (.1, -.1, .3), (-.1, -.1, .3)])
CA = np.array([(-.1, .1, .3), (.05, .08, .3), (.35, -.45, .3), (-.01, -.25, .3)])
NS = np.array([(-.1, .1, .15), (.1, .1, .2), (.1, -.1, .25), (-.1, -.1, .3)])
NA = np.array([(-.1, .1, .15), (.05, .08, .2), (.35, -.45, .25), (-.01, -.25, .3)])
CONFIGS = {'d01_d02': (((0, 1), (0, 2)), (0, 1)), 'd01_d23': (((0, 1), (2, 3)), (0, 1)),
           'd12_d03_frame23': (((1, 2), (0, 3)), (2, 3))}


def _cloud(rng, cam, n=4):
    while True:
        P = H.random_visible_points(rng, cam, n, dist=(0.4, 2.0))
        ps = P / np.linalg.norm(P, axis=1)[:, None]
        sep = np.linalg.norm(ps[:, None] - ps[None], axis=2) + 10 * np.eye(n)
        ng = np.linalg.norm(ps.mean(axis=0))
        if sep.min() > 0.1 and 0.1 < ng < 0.97:
            return P


def _desired(rng, P, max_angle=2.5):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return P @ exp_so3(axis * rng.uniform(0.3, max_angle)).T + rng.normal(scale=0.1, size=3)


@pytest.mark.parametrize('cam_id', H.CAMERA_IDS)
@pytest.mark.parametrize('config', tuple(CONFIGS))
def test_point_cloud_matrix_matches_finite_differences(cam_id, config):
    cam = CAMS[cam_id]
    pairs, frame = CONFIGS[config]
    rng = np.random.default_rng(H.seed_of(cam_id, config))
    zetas = []
    for _ in range(N_POSES):
        P = _cloud(rng, cam)
        feat = PointCloudDecoupled(4, pairs, frame)
        feat.set_desired(_desired(rng, P))
        L = H.check_family_fd(feat, P, P, rng)
        zetas.append(np.linalg.norm(feat.from_geometry(P)[3:]))
        np.testing.assert_array_equal(L[:3, 3:], 0.0)           # block lower triangular
    assert np.median(zetas) > 0.3                               # exact ζ rows away from 0


def test_point_cloud_with_more_points_and_from_image():
    rng = np.random.default_rng(4)
    for cam_id in H.CAMERA_IDS:
        cam = CAMS[cam_id]
        for _ in range(10):
            P = _cloud(rng, cam, n=6)
            feat = PointCloudDecoupled(6, ((0, 5), (2, 4)), (3, 1))
            feat.set_desired(_desired(rng, P))
            H.check_family_fd(feat, P, P, rng)
            m = cam.pixel_to_metric(cam.project(P))
            np.testing.assert_allclose(feat.from_image(m, cam), feat.from_geometry(P), atol=1e-9)


def test_r_row_is_the_printed_3_4_for_four_points_and_goal_form():
    """L_r = ((2‖g‖−1)/(2r‖g‖)) gᵀ Σ Γ_i/‖cP_i‖ (3.4); at the goal L = [[L_v, 0], [L_ωv, −I3]]."""
    cP = pose_from_tu([0.02, -0.01, 0.3], [0.1, -0.2, 0.05])
    P = CA @ cP[:3, :3].T + cP[:3, 3]
    feat = PointCloudDecoupled()
    s = feat.set_desired(P)
    np.testing.assert_allclose(s[3:], 0.0, atol=1e-12)
    ps = spherical_projection(P)
    g = ps.mean(axis=0)
    ng = np.linalg.norm(g)
    r = np.sqrt(1 - (2 * ng - 1) ** 2)
    np.testing.assert_allclose(s[0], r)
    S = sum((np.eye(3) - np.outer(p, p)) / np.linalg.norm(Pi) for p, Pi in zip(ps, P))
    L = feat.interaction_matrix(s, P)
    np.testing.assert_allclose(L[0, :3], (2 * ng - 1) / (2 * r * ng) * g @ S, atol=1e-12)
    L_v, L_wv = feat.blocks(P)
    np.testing.assert_allclose(L[3:, 3:], -np.eye(3), atol=1e-12)
    np.testing.assert_allclose(L[3:, :3], L_wv, atol=1e-12)
    assert feat.labels() == ('r', 'd01', 'd02', 'zeta_x', 'zeta_y', 'zeta_z')


def test_pure_rotation_keeps_the_translation_part_and_zeta_decays():
    """s_nt is rotation invariant, and ω = λζ decays ζ exponentially (thesis 3.6)."""
    P = NA + np.array([0.0, 0.0, 0.1])
    feat = PointCloudDecoupled()
    s_star = feat.set_desired(P)
    R = exp_so3([0.3, -0.5, 0.9])
    s = feat.from_geometry(P @ R)              # the camera rotated by R
    np.testing.assert_allclose(s[:3], s_star[:3], atol=1e-12)
    L = feat.interaction_matrix(s, P @ R)
    zdot = L[3:, 3:] @ (0.5 * s[3:])
    np.testing.assert_allclose(zdot, -0.5 * s[3:], atol=1e-12)


def test_coplanar_symmetric_set_is_singular_at_centred_fronto_parallel_poses():
    """Digest §4.2: with CS, L_v loses rank at every centred fronto-parallel pose."""
    for z in (0.25, 0.5, 0.85):
        feat = PointCloudDecoupled()
        for pts, singular in ((CS, True), (CA, False), (NS, False)):
            P = pts + np.array([0.0, 0.0, z - 0.3])
            feat.set_desired(P)
            sv = np.linalg.svd(feat.blocks(P)[0], compute_uv=False)
            assert (sv[-1] < 1e-10 * sv[0]) == singular, (z, sv)


def _camera_points(oTc, oP):
    cTo = inv(oTc)
    return oP @ cTo[:3, :3].T + cTo[:3, 3]


def _servo_c1(pairs, k=2.0, dt=0.05, steps=800, lam=0.5):
    """Thesis §3.2.4 case C1 with the law (3.7): CA points, |P̂_zi| = k|P*_zi|."""
    cTo_star = pose_from_tu([0, 0, .25], [0, 0, 0])
    feat = PointCloudDecoupled(4, pairs)
    P_star = _camera_points(inv(cTo_star), CA)
    s_star = feat.set_desired(P_star)
    z_hat = k * np.abs(P_star[:, 2])
    oTc = inv(pose_from_tu([.45, .40, .07], [-.43, .43, .02]))
    path, conds = 0.0, []
    for _ in range(steps):
        ps = spherical_projection(_camera_points(oTc, CA))
        s = feat.from_sphere(ps)
        P_hat = estimated_points(ps, distance_from_depth_guess(ps, z_hat))
        L_hat = feat.interaction_matrix(s, P_hat)
        conds.append(np.linalg.cond(feat.blocks(_camera_points(oTc, CA))[0]))
        v = -lam * np.linalg.solve(L_hat, feat.error(s, s_star))
        new = oTc @ exp_se3(dt * v)
        path += np.linalg.norm(new[:3, 3] - oTc[:3, 3])
        oTc = new
    dt_err, rot_err = pose_error(inv(oTc), cTo_star)
    return np.linalg.norm(feat.error(s, s_star)), dt_err, rot_err, path, max(conds), oTc


def test_scenario_c1_d02_is_ill_conditioned_and_d23_is_not():
    """Thesis Fig. 3.12: with (r, d01, d02, ζ) C1 misbehaves; (r, d01, d23, ζ) converges."""
    e23, t23, r23, path23, cond23, _ = _servo_c1(((0, 1), (2, 3)))
    assert e23 < 1e-6 and t23 < 1e-6 and r23 < 1e-6
    assert path23 < 0.6 and cond23 < 50
    e02, _, _, path02, cond02, _ = _servo_c1(((0, 1), (0, 2)))
    assert cond02 > 500            # L_v comes close to singular along the way
    assert path02 > 5 * path23     # a long detour of the camera


#: where the d02 run below ends with numpy's OpenBLAS on its Haswell kernel (issue 29)
FALSE_GOAL = np.array([
    [9.6590180608082876e-01, -2.5555994603354198e-01, 4.1506806587880085e-02,
     -6.9033931893416087e-04],
    [-2.5590023831651865e-01, -9.1796254664370236e-01, 3.0308386791275410e-01,
     -4.8191893556765152e-04],
    [-3.9354403048963704e-02, -3.0337085710848954e-01, -9.5205953281185218e-01,
     8.4999096182423750e-01],
    [0.0, 0.0, 0.0, 1.0]])


def test_scenario_c1_d02_false_goal_is_the_mirror_image():
    """
    With exact depths d02 has a false goal: s = s* 0.62 m / 2.8 rad from the goal (digest §4.2).

    The image there is the mirror of the desired one in the plane (C, p0s, p1s):
    r, every d_ij and ζ built on (P0, P1) are invariant under that reflection.
    Which of the two goals the run reaches is decided by rounding (issue 29): it passes
    where cond(L_v) ~ 3e4, and with OpenBLAS's Sandybridge kernel instead of Haswell it ends
    at the true goal.  So the run is held to s ≈ s* (either goal), and the false goal is
    checked where the Haswell run ends (FALSE_GOAL), which is rounding-proof.
    """
    e02, t02, r02, _, _, _ = _servo_c1(((0, 1), (0, 2)), k=1.0)
    assert e02 < 1e-3 and (t02 > 0.3 and r02 > 2.0 or t02 < 1e-6 and r02 < 1e-5)
    cTo_star = pose_from_tu([0, 0, .25], [0, 0, 0])
    feat = PointCloudDecoupled(4, ((0, 1), (0, 2)))
    s_star = feat.set_desired(_camera_points(inv(cTo_star), CA))
    ps = spherical_projection(_camera_points(FALSE_GOAL, CA))
    assert np.linalg.norm(feat.error(feat.from_sphere(ps), s_star)) < 1e-4
    t_err, r_err = pose_error(inv(FALSE_GOAL), cTo_star)
    assert t_err == pytest.approx(0.617, abs=1e-3) and r_err == pytest.approx(2.83, abs=1e-2)
    ps_star = spherical_projection(CA + np.array([0.0, 0.0, 0.25]))
    n = np.cross(ps_star[0], ps_star[1])
    n /= np.linalg.norm(n)
    mirror = np.eye(3) - 2 * np.outer(n, n)
    assert np.abs(ps - ps_star).max() > 0.5
    assert np.abs(ps - ps_star @ mirror.T).max() < 1e-3


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2 ** 31))
def test_decoupled_vector_is_blind_to_the_mirror_in_the_frame_plane(seed):
    """Reflecting the spherical image in the plane (C, p_is, p_js) of the frame pair leaves s."""
    rng = np.random.default_rng(seed)
    P = _cloud(rng, CAMS['paracatadioptric'])
    ps = spherical_projection(P)
    for pairs in (((0, 1), (0, 2)), ((0, 1), (2, 3))):
        feat = PointCloudDecoupled(4, pairs)
        feat.set_desired_from_sphere(ps)
        n = np.cross(ps[0], ps[1])
        n /= np.linalg.norm(n)
        mirrored = ps @ (np.eye(3) - 2 * np.outer(n, n)).T
        np.testing.assert_allclose(feat.from_sphere(mirrored), feat.from_sphere(ps), atol=1e-9)


def test_point_cloud_bad_configurations():
    with pytest.raises(ValueError):
        PointCloudDecoupled(4, ((0, 1), (1, 0)))
    with pytest.raises(ValueError):
        PointCloudDecoupled(4, ((0, 1), (0, 4)))
    with pytest.raises(ValueError):
        PointCloudDecoupled(2)
    with pytest.raises(FeatureError):
        PointCloudDecoupled().from_geometry(CA)              # V* not set
    feat = PointCloudDecoupled()
    feat.set_desired(CA)
    same = np.array([[0, 0, 1.0], [0, 0, 2.0], [0, 0, 3.0], [0, 0, 1.5]])
    with pytest.raises(SingularConfiguration):
        feat.from_geometry(same)
    with pytest.raises(FeatureError):
        feat.interaction_matrix(np.zeros(6), np.zeros((4, 3)))
