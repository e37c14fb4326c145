"""The thesis's decoupled laws (3.2), (3.5), (3.9), (3.14), (3.18) on L̂ and e arrays."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.control.decoupled import (lower_triangular_twist, marked_sphere_3d_twist,
                                           marked_sphere_interaction, marked_sphere_twist,
                                           point_cloud_twist, SingularLaw, sphere_twist,
                                           unicycle_point_twist, upper_triangular_twist)
from vs_ros.core.control.estimates import point_distance_estimate, scaled_depths
from vs_ros.core.control.task import VisualServoTask
from vs_ros.core.geometry.se3 import exp_se3, log_so3, make_pose, pose_from_tu, skew


def _random_block(rng, n, n_top, lower):
    L = rng.standard_normal((n, n)) + 3 * np.eye(n)
    if lower:
        L[:n_top, n_top:] = 0
    else:
        L[n_top:, :n_top] = 0
    return L


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 5), st.booleans())
def test_triangular_solves_equal_minus_lambda_inverse(seed, n_top, lower):
    rng = np.random.default_rng(seed)
    L = _random_block(rng, 6, n_top, lower)
    e = rng.standard_normal(6)
    law = lower_triangular_twist if lower else upper_triangular_twist
    np.testing.assert_allclose(law(L, e, n_top, 0.3), -0.3 * np.linalg.solve(L, e),
                               atol=1e-9)


def test_triangular_law_refuses_a_full_matrix():
    L = np.eye(6) + 0.5
    with pytest.raises(ValueError):
        lower_triangular_twist(L, np.ones(6), 3, 0.1)


def test_point_cloud_law_is_3_5():
    rng = np.random.default_rng(1)
    L_v = rng.standard_normal((3, 3)) + 2 * np.eye(3)
    L_wv = rng.standard_normal((3, 3))
    e_t, zeta = rng.standard_normal(3), rng.standard_normal(3)
    u = point_cloud_twist(L_v, L_wv, e_t, zeta, 0.5)
    v = -0.5 * np.linalg.solve(L_v, e_t)
    np.testing.assert_allclose(u[:3], v)
    np.testing.assert_allclose(u[3:], L_wv @ v + 0.5 * zeta)      # ω = L_ωv v + λζ


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=3, max_size=3), st.floats(0.05, 5))
def test_sphere_law_is_the_pseudo_inverse_closed_form(s, R_hat):
    s = np.array(s) + np.array([0, 0, 4.0])
    s_star = np.array([0.1, -0.2, 3.0])
    L_hat = np.hstack([-np.eye(3) / R_hat, skew(s)])
    expected = -0.4 * np.linalg.pinv(L_hat) @ (s - s_star)
    np.testing.assert_allclose(sphere_twist(s, s_star, R_hat, 0.4), expected, atol=1e-9)


@pytest.mark.parametrize('ratio', [0.5, 5.0])
def test_sphere_law_closed_loop_converges_for_any_positive_radius_estimate(ratio):
    R = 0.05
    cTo = make_pose(np.eye(3), [0.3, -0.2, 1.0])      # sphere centre O at the object origin
    s_star = np.array([0.0, 0.0, 0.5]) / R
    for _ in range(800):
        s = cTo[:3, 3] / R
        cTo = exp_se3(-0.2 * sphere_twist(s, s_star, ratio * R, 0.5)) @ cTo
    np.testing.assert_allclose(cTo[:3, 3] / R, s_star, atol=1e-6)     # Theorem 3.2


@pytest.mark.parametrize('ratio', [1.0, 0.5, 2.0])
def test_marked_sphere_law_reaches_the_pose(ratio):
    R = 0.095
    cTo_star = make_pose(np.eye(3), [0.0, 0.0, 0.6])
    cTo = pose_from_tu([0.2, -0.1, 0.9], [0.4, -0.6, 1.2])
    for _ in range(800):
        s = cTo[:3, 3] / R
        tu = log_so3(cTo_star[:3, :3] @ cTo[:3, :3].T)           # θu(c*R_c)
        u = marked_sphere_twist(s, cTo_star[:3, 3] / R, tu, ratio * R, 0.5)
        cTo = exp_se3(-0.2 * u) @ cTo
    np.testing.assert_allclose(cTo, cTo_star, atol=1e-6)           # Theorem 3.5


def test_marked_sphere_rotation_part_is_minus_lambda_tu():
    tu = np.array([0.3, -1.0, 2.5])
    u = marked_sphere_twist(np.array([0.1, 0.2, 5.0]), np.zeros(3), tu, 0.1, 0.2)
    np.testing.assert_allclose(u[3:], -0.2 * tu, atol=1e-12)
    L = marked_sphere_interaction(np.array([0.1, 0.2, 5.0]), tu, 0.1)
    np.testing.assert_allclose(L @ u, -0.2 * np.concatenate([[0.1, 0.2, 5.0], tu]), atol=1e-12)
    Rc = pose_from_tu([0, 0, 0], [0.1, 0.2, 0.3])[:3, :3]
    u3 = marked_sphere_3d_twist(np.array([0.1, 0, 0]), tu, Rc, 0.1, 0.2)
    np.testing.assert_allclose(u3[:3], -0.2 * 0.1 * Rc.T @ [0.1, 0, 0])


def _spherical(P):
    ps = P / np.linalg.norm(P)
    return np.array([np.arccos(ps[2]), np.arctan2(ps[1], ps[0])])


@pytest.mark.parametrize('use_estimate', [False, True])
def test_unicycle_point_law_3_2_closed_loop(use_estimate):
    P = np.array([1.0, 0.5, -0.3])                  # dead-zone sensor: the point is below
    P_star = np.array([0.3, 1.2, -0.3])
    phi_s, th_s = _spherical(P_star)
    for _ in range(800):
        phi, th = _spherical(P)
        n = (point_distance_estimate(P / np.linalg.norm(P), 0.8) if use_estimate
             else np.linalg.norm(P))
        vy, wz = unicycle_point_twist(phi, th, phi_s, th_s, n, 0.1)
        T = exp_se3(np.array([0, vy, 0, 0, 0, wz]))
        P = T[:3, :3].T @ (P - T[:3, 3])            # the point in the moved camera frame
    np.testing.assert_allclose(_spherical(P), [phi_s, th_s], atol=1e-6)


def test_unicycle_law_equals_task_on_two_dof_columns():
    P = np.array([1.0, 0.5, -0.3])
    N = np.linalg.norm(P)
    phi, th = _spherical(P)
    c, s, cp, sp = np.cos(th), np.sin(th), np.cos(phi), np.sin(phi)
    L = np.array([[-c * cp / N, -s * cp / N, sp / N, s, -c, 0],        # thesis 2.15
                  [s / (N * sp), -c / (N * sp), 0, c * cp / sp, s * cp / sp, -1]])
    e = np.array([phi - 1.9, th - 1.2])
    task = VisualServoTask(0.1, 'current', dof=('vy', 'wz'))
    r = task.compute(e, L)
    vy, wz = unicycle_point_twist(phi, th, 1.9, 1.2, N, 0.1)
    np.testing.assert_allclose(r.twist, [0, vy, 0, 0, 0, wz], atol=1e-12)
    assert r.rank == 2


def test_unicycle_law_singular_when_l_v_vanishes():
    with pytest.raises(SingularLaw):
        unicycle_point_twist(1.0, 0.0, 1.0, 0.5, 1.0, 0.1)


def test_estimates():
    ps = np.array([0.6, 0.0, 0.8])
    assert point_distance_estimate(ps, 0.8) == pytest.approx(1.0)
    np.testing.assert_allclose(scaled_depths([-0.3, 0.3], 2.0), [0.6, 0.6])
    with pytest.raises(ValueError):
        point_distance_estimate(np.array([1.0, 0, 0]))
