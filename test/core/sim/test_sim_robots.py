"""Tests of the simulated robots: exact integration, limits, input validation."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.geometry.se3 import (
    exp_se3, exp_so3, inv, log_se3, make_pose, pose_from_tu, rotx, skew)
from vs_ros.core.sim.robots import DEFAULT_BASE_T_CAMERA, FreeFlyingCamera, UnicycleRobot

finite = st.floats(-1.0, 1.0, allow_nan=False)
vec3 = st.tuples(finite, finite, finite).map(np.array)


def _first_order_steps(T, twist, dt, n):
    """Integrate ``Ṫ = T ξ^`` with n explicit Euler steps (re-orthonormalised)."""
    h = dt / n
    R, t = T[:3, :3].copy(), T[:3, 3].copy()
    W = skew(twist[3:])
    for _ in range(n):
        t = t + h * R @ twist[:3]
        R = R + h * R @ W
        U, _, Vt = np.linalg.svd(R)
        R = U @ Vt
    return make_pose(R, t)


def test_exact_step_matches_ten_thousand_small_first_order_steps():
    """Check: exact step matches ten thousand small first order steps."""
    T0 = pose_from_tu([0.1, -0.2, 0.3], [0.3, -0.1, 0.2])
    twist = np.array([0.3, -0.2, 0.5, 0.4, -0.7, 0.9])
    cam = FreeFlyingCamera(T0)
    T1 = cam.step(twist, 1.0)
    ref = _first_order_steps(T0, twist, 1.0, 10_000)
    assert np.allclose(T1, ref, atol=2e-4)
    # the opposite twist ends far away: the test sees a sign error
    assert not np.allclose(T0 @ exp_se3(-twist), ref, atol=1e-2)


@settings(max_examples=30, deadline=None)
@given(vec3, vec3, st.floats(0.01, 0.5), st.floats(0.01, 0.5))
def test_steps_compose_and_recover_the_twist(v, w, dt1, dt2):
    """Check: steps compose and recover the twist."""
    twist = np.concatenate([v, w])
    a = FreeFlyingCamera(pose_from_tu([0, 0, 1], [0.1, 0.2, 0.3]))
    a.step(twist, dt1)
    a.step(twist, dt2)
    b = FreeFlyingCamera(pose_from_tu([0, 0, 1], [0.1, 0.2, 0.3]))
    b.step(twist, dt1 + dt2)
    assert np.allclose(a.pose, b.pose, atol=1e-9)
    # the motion in the camera frame is exp(dt ξ)
    rel = inv(pose_from_tu([0, 0, 1], [0.1, 0.2, 0.3])) @ b.pose
    assert np.allclose(log_se3(rel), (dt1 + dt2) * twist, atol=1e-7)


def test_fixed_point_moves_as_minus_v_plus_P_cross_omega():
    """Thesis 2.10: cṖ = −v + [cP]× ω for a point fixed in the world."""
    T0 = pose_from_tu([0.2, 0.1, -0.3], [0.1, 0.4, -0.2])
    oP = np.array([0.3, -0.5, 2.0, 1.0])
    twist = np.array([0.2, -0.1, 0.3, 0.5, -0.4, 0.2])
    h = 1e-6
    cam = FreeFlyingCamera(T0)
    cP0 = (inv(T0) @ oP)[:3]
    cP1 = (inv(cam.step(twist, h)) @ oP)[:3]
    expected = -twist[:3] + np.cross(cP0, twist[3:])
    assert np.allclose((cP1 - cP0) / h, expected, atol=1e-5)


@settings(max_examples=40, deadline=None)
@given(vec3, vec3, st.floats(0.05, 2.0), st.floats(0.05, 2.0))
def test_velocity_limits_keep_the_twist_direction(v, w, ml, ma):
    """Check: velocity limits keep the twist direction."""
    twist = 3.0 * np.concatenate([v, w])
    cam = FreeFlyingCamera(np.eye(4), max_linear=ml, max_angular=ma)
    cam.step(twist, 0.1)
    out = cam.twist
    assert np.linalg.norm(out[:3]) <= ml + 1e-12
    assert np.linalg.norm(out[3:]) <= ma + 1e-12
    if np.linalg.norm(twist) > 0:
        s = np.linalg.norm(out) / np.linalg.norm(twist)
        assert s <= 1 + 1e-12
        assert np.allclose(out, s * twist, atol=1e-12)
        # the scale is the largest allowed: one of the limits is active or none needed
        nv, nw = np.linalg.norm(twist[:3]), np.linalg.norm(twist[3:])
        s_ref = min(1.0, ml / nv if nv > 0 else 1.0, ma / nw if nw > 0 else 1.0)
        assert s == pytest.approx(s_ref, rel=1e-9, abs=1e-12)


def test_acceleration_limits_bound_the_change_and_converge():
    """Check: acceleration limits bound the change and converge."""
    cam = FreeFlyingCamera(np.eye(4), max_linear_acc=1.0, max_angular_acc=2.0)
    cmd = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 3.0])
    dt = 0.1
    prev = cam.twist
    for _ in range(14):
        cam.step(cmd, dt)
        d = cam.twist - prev
        assert np.linalg.norm(d[:3]) <= 1.0 * dt + 1e-12
        assert np.linalg.norm(d[3:]) <= 2.0 * dt + 1e-12
        # direction of the change is the direction of the request
        req = cmd - prev
        assert abs(d[0] * req[5] - d[5] * req[0]) < 1e-12
        prev = cam.twist
    assert not np.allclose(prev, cmd)
    for _ in range(10):
        cam.step(cmd, dt)
    assert np.allclose(cam.twist, cmd)


@pytest.mark.parametrize('bad', [
    [0, 0, 0, 0, 0, np.nan], [np.inf, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0], np.zeros((6, 1)),
    np.zeros(7)])
def test_invalid_twists_are_rejected_without_state_change(bad):
    """Check: invalid twists are rejected without state change."""
    cam = FreeFlyingCamera(pose_from_tu([0, 0, 1], [0, 0.1, 0]))
    cam.step(np.array([0.1, 0, 0, 0, 0, 0.2]), 0.1)
    pose, twist = cam.pose, cam.twist
    with pytest.raises(ValueError):
        cam.step(bad, 0.1)
    assert np.array_equal(cam.pose, pose)
    assert np.array_equal(cam.twist, twist)


@pytest.mark.parametrize('kw', [{'max_linear': 0}, {'max_angular': -1},
                                {'max_linear_acc': np.nan}])
def test_invalid_limits_raise(kw):
    """Check: invalid limits raise."""
    with pytest.raises(ValueError):
        FreeFlyingCamera(np.eye(4), **kw)


def test_bad_pose_and_dt_raise():
    """Check: bad pose and dt raise."""
    with pytest.raises(ValueError):
        FreeFlyingCamera(np.ones((4, 4)))
    cam = FreeFlyingCamera(np.eye(4))
    with pytest.raises(ValueError):
        cam.step(np.zeros(6), -0.1)
    with pytest.raises(ValueError):
        cam.step(np.zeros(6), np.nan)


# --- unicycle ----------------------------------------------------------------------
def _unicycle_euler(state, v, w, dt, n):
    x, y, th = state
    h = dt / n
    for _ in range(n):
        x += h * v * np.cos(th)
        y += h * v * np.sin(th)
        th += h * w
    return np.array([x, y, th])


@settings(max_examples=25, deadline=None)
@given(st.floats(-1, 1), st.floats(-2, 2), st.floats(-3, 3))
def test_unicycle_arc_matches_sub_stepping_and_the_exponential(v, w, yaw):
    """Check: unicycle arc matches sub stepping and the exponential."""
    rob = UnicycleRobot(0.3, -0.2, yaw)
    start = rob.state
    base0 = rob.base_pose
    rob.step([v, w], 1.0)
    ref = _unicycle_euler(start, v, w, 1.0, 10_000)
    assert np.allclose(rob.state, ref, atol=1e-3)
    assert np.allclose(rob.base_pose, base0 @ exp_se3([v, 0, 0, 0, 0, w]), atol=1e-9)


def test_unicycle_straight_line_and_small_rotation_series():
    """Check: unicycle straight line and small rotation series."""
    rob = UnicycleRobot()
    rob.step([1.0, 1e-9], 2.0)
    assert np.allclose(rob.state, [2.0, 2e-9 * 1.0, 2e-9], atol=1e-12)


def test_default_mount_gives_only_camera_vy_and_wz():
    """Thesis §3.1: base forward speed → camera v_y, yaw rate → camera ω_z."""
    rob = UnicycleRobot()
    tw = rob.camera_twist([0.4, 0.3])
    assert np.allclose(tw, [0, 0.4, 0, 0, 0, 0.3])
    assert np.allclose(rob.base_velocity([0.4, 0.3]), [0.4, 0.3])
    assert np.allclose(rob.bTc, DEFAULT_BASE_T_CAMERA)


def test_camera_twist_matches_the_camera_motion_for_a_misaligned_mount():
    """Check: camera twist matches the camera motion for a misaligned mount."""
    bTc = UnicycleRobot.mount(height=0.4, tilt=0.15, tilt_azimuth=0.7, offset=(0.1, -0.05))
    rob = UnicycleRobot(1.0, 2.0, 0.5, bTc=bTc)
    c0 = rob.pose
    vel = np.array([0.5, -0.8])
    dt = 0.3
    rob.step(vel, dt)
    measured = log_se3(inv(c0) @ rob.pose) / dt
    assert np.allclose(measured, rob.camera_twist(vel), atol=1e-9)
    # the tilt produces camera DOF beyond (v_y, ω_z), and the inverse still holds
    tw = rob.camera_twist(vel)
    assert abs(tw[3]) + abs(tw[4]) > 1e-3
    assert np.allclose(rob.base_velocity(tw[[1, 5]]), vel)


def test_unicycle_limits_keep_the_curvature():
    """Check: unicycle limits keep the curvature."""
    rob = UnicycleRobot(max_linear=0.2, max_angular=0.5)
    rob.step([1.0, 1.0], 0.1)
    v, w = rob.velocity
    assert v == pytest.approx(0.2)
    assert w / v == pytest.approx(1.0)
    rob2 = UnicycleRobot(max_linear_acc=1.0, max_angular_acc=1.0)
    rob2.step([1.0, -2.0], 0.1)
    assert np.allclose(rob2.velocity, [0.05, -0.1])


def test_unicycle_rejects_bad_input_without_state_change():
    """Check: unicycle rejects bad input without state change."""
    rob = UnicycleRobot(0.0, 0.0, 0.1)
    rob.step([0.1, 0.1], 0.5)
    s, vel = rob.state, rob.velocity
    for bad in ([np.nan, 0], [0, np.inf], [1, 2, 3]):
        with pytest.raises(ValueError):
            rob.step(bad, 0.1)
    assert np.array_equal(rob.state, s) and np.array_equal(rob.velocity, vel)


def test_uncontrollable_dof_raise():
    """Check: uncontrollable dof raise."""
    rob = UnicycleRobot()
    with pytest.raises(ValueError):
        rob.base_velocity([0.1, 0.1], dof=(0, 2))       # camera vx and vz: not produced


def test_mount_rotation_is_rigid():
    """Check: mount rotation is rigid."""
    bTc = UnicycleRobot.mount(tilt=0.2)
    R = bTc[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3))
    # tilt of the optical axis from the vertical equals the requested tilt
    assert np.arccos(R[2, 2]) == pytest.approx(0.2)
    assert np.allclose(UnicycleRobot.mount()[:3, :3], exp_so3([0, 0, -np.pi / 2]))
    assert not np.allclose(bTc[:3, :3], rotx(0.0))
