"""SE(3) conventions: exp/log round trips, θu near π, exact twist integration."""

from hypothesis import example, given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.geometry import se3

unit = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(
    lambda v: np.linalg.norm(v) > 1e-3).map(lambda v: np.asarray(v) / np.linalg.norm(v))


@settings(max_examples=200, deadline=None)
@given(unit, st.floats(0.0, np.pi))
def test_log_inverts_exp_up_to_pi(u, theta):
    R = se3.exp_so3(theta * u)
    tu = se3.log_so3(R)
    assert np.allclose(se3.exp_so3(tu), R, atol=1e-12)
    assert abs(np.linalg.norm(tu) - theta) < 1e-9
    if theta < np.pi - 1e-6:
        assert np.allclose(tu, theta * u, atol=1e-9)


@pytest.mark.parametrize('theta', [np.pi, np.pi - 1e-9, 3.14, 1e-12, 0.0])
def test_log_is_accurate_at_the_extremes(theta):
    u = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    R = se3.exp_so3(theta * u)
    tu = se3.log_so3(R)
    assert abs(np.linalg.norm(tu) - theta) < 1e-9
    assert np.allclose(se3.exp_so3(tu), R, atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-2, 2), min_size=6, max_size=6))
def test_exp_se3_log_se3_round_trip(xi):
    xi = np.asarray(xi)
    if np.linalg.norm(xi[3:]) >= np.pi - 1e-3:
        return
    assert np.allclose(se3.log_se3(se3.exp_se3(xi)), xi, atol=1e-9)


@settings(max_examples=10, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=6, max_size=6), st.floats(0.1, 2.0))
def test_exponential_map_equals_fine_substepped_integration(xi, dt):
    """A constant camera-frame twist over dt: exact map vs 20 000 first-order sub-steps."""
    xi = np.asarray(xi)
    T0 = se3.pose_from_tu([0.1, -0.2, 0.3], [0.2, 0.1, -0.3])
    exact = se3.integrate_twist(T0, xi, dt)
    n = 20000
    h = dt / n
    T = T0.copy()
    hat = np.zeros((4, 4))
    hat[:3, :3] = se3.skew(xi[3:])
    hat[:3, 3] = xi[:3]
    step = np.eye(4) + h * hat + 0.5 * (h * hat) @ (h * hat)   # 2nd order, error O(h^3) per step
    for _ in range(n):
        T = T @ step
    assert np.allclose(T, exact, atol=1e-8)


def test_fixed_point_moves_as_minus_v_plus_p_cross_omega():
    """cṖ = −v + [cP]× ω (thesis 2.10) under the integration convention."""
    oTc = se3.pose_from_tu([0.3, 0.1, -2.0], [0.1, 0.2, 0.3])
    oP = np.array([0.2, -0.1, 0.5, 1.0])
    xi = np.array([0.1, -0.3, 0.2, 0.4, -0.2, 0.1])
    h = 1e-6
    cP = lambda T: (se3.inv(T) @ oP)[:3]  # noqa: E731
    rate = (cP(se3.integrate_twist(oTc, xi, h)) - cP(se3.integrate_twist(oTc, xi, -h))) / (2 * h)
    P = cP(oTc)
    assert np.allclose(rate, -xi[:3] + np.cross(P, xi[3:]), atol=1e-7)


@settings(max_examples=50, deadline=None)
@given(unit, st.floats(0.05, 3.0), st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_L_omega_is_the_rate_of_thetau_of_cstar_R_c(u, theta, w):
    """d/dt θu(c*R_c) = L_ω ω when the camera rotates with ω (thesis 1.32)."""
    w = np.asarray(w)
    R = se3.exp_so3(theta * u)            # c*R_c
    h = 1e-6
    f = lambda t: se3.log_so3(R @ se3.exp_so3(t * w))  # noqa: E731
    num = (f(h) - f(-h)) / (2 * h)
    assert np.allclose(num, se3.L_omega(theta * u) @ w, atol=1e-6)


def test_adjoint_maps_twists_between_frames():
    T = se3.pose_from_tu([0.5, -0.2, 1.0], [0.3, -0.1, 0.7])
    xi = np.array([0.2, 0.1, -0.3, 0.05, -0.2, 0.3])
    # moving frame b with xi (in b) equals moving frame a with Ad(T) xi (in a), T = aTb
    h = 1e-3
    lhs = T @ se3.exp_se3(h * xi) @ se3.inv(T)
    rhs = se3.exp_se3(h * se3.adjoint(T) @ xi)
    assert np.allclose(lhs, rhs, atol=1e-12)


def test_pose_error_and_inverse():
    T = se3.pose_from_tu([1.0, 2.0, 3.0], [0.0, 0.0, 0.5])
    assert np.allclose(se3.inv(T) @ T, np.eye(4))
    dt, dr = se3.pose_error(T, se3.pose_from_tu([1.0, 2.0, 3.5], [0.0, 0.0, 0.0]))
    assert dt == pytest.approx(0.5) and dr == pytest.approx(0.5)


@settings(max_examples=200, deadline=None)
@given(axis=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda a: sum(x * x for x in a) > 1e-6),
       angle=st.one_of(st.floats(0.0, np.pi), st.floats(np.pi - 1e-6, np.pi),
                       st.floats(0.0, 1e-5)))
@example(axis=(0.779296875, 0.779296875, 1.0), angle=0.779296875)    # 1 ulp off with AVX-512
def test_plain_python_log_and_left_jacobian_are_the_numpy_ones(axis, angle):
    """
    ``log_so3_py`` is ``log_so3`` to 8 ulps per component, ``L_omega_minus_py`` to 16 eps.

    Not bit for bit (issue 29): the quaternion is the same IEEE arithmetic in both
    (exact, same branches), but its norm is BLAS ``ddot`` against a Python sum (order
    and FMA: ≤ 2 ulps) and numpy's ``arctan2``/``sin`` use SIMD code on some CPUs
    (AVX-512: SVML, ≤ 4 ulps) against libm (< 1 ulp).  θu = 2 atan2(‖q_v‖, w) q_v/‖q_v‖ is a
    product of those: relative error ≤ 4 (atan2) + 1 (its inputs' ratio) + 3 (the three
    roundings after) = 8 ulps of each component, whatever its size.  L = I − θ/2 [u]× +
    c [u]×², c = 1 − sinc θ / sinc²(θ/2): the three SIMD ``sin`` and five roundings give
    c to 14.5 ulps of sinc θ / sinc²(θ/2) ≤ 1, θ and u add ≤ 2: 16 eps absolute on the
    entries (|entries| ≤ 1 + π/2 + 1).
    """
    eps = np.finfo(float).eps
    a = np.array(axis) / np.linalg.norm(axis)
    R = se3.exp_so3(angle * a)
    tu = se3.log_so3(R)
    np.testing.assert_allclose(np.array(se3.log_so3_py(R.tolist())), tu, rtol=8 * eps, atol=0)
    np.testing.assert_allclose(np.array(se3.L_omega_minus_py(tuple(tu))), se3.L_omega_minus(tu),
                               rtol=0, atol=16 * eps)
