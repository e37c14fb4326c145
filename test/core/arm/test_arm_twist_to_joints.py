"""The camera-twist-to-joints step: against a brute-force solve, signs, limits, bad input."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.optimize import least_squares

from vs_ros.core.arm.models import make_arm, panda, ur5e
from vs_ros.core.arm.scenarios import HAND_EYE
from vs_ros.core.arm.simulated import SimulatedArm
from vs_ros.core.arm.twist_to_joints import (
    damped_least_squares, scale_to_limits, TwistToJoints)
from vs_ros.core.geometry.se3 import inv, log_se3, make_pose, rotx

unit = st.floats(0.05, 0.95)


def _q(arm, u):
    return arm.q_min + np.array(u) * (arm.q_max - arm.q_min)


@pytest.mark.parametrize('name', ['ur5e', 'panda'])
@pytest.mark.parametrize('mount', ['eye_in_hand', 'eye_to_hand'])
def test_step_matches_a_brute_force_damped_least_squares_solve(name, mount):
    """Check: q̇ minimises ‖J_c q̇ − v‖² + μ²‖q̇‖² as scipy's least_squares finds it."""
    arm = make_arm(name)
    bTc = make_pose(rotx(np.pi), [0.4, 0.1, 1.2])
    step = TwistToJoints(arm, mount, eTc=HAND_EYE, bTc=bTc, sigma_threshold=0.05,
                         damping_max=0.1)

    @settings(max_examples=25, deadline=None)
    @given(st.lists(unit, min_size=arm.n, max_size=arm.n),
           st.lists(st.floats(-0.05, 0.05), min_size=6, max_size=6))
    def check(u, v):
        q, v = _q(arm, u), np.array(v)
        cmd = step.command(q, v)
        assert cmd.ok and cmd.scale == 1.0
        J = step.camera_jacobian(q)
        mu = cmd.damping

        def residual(x):
            return np.r_[J @ x - v, mu * x]

        ref = least_squares(residual, np.zeros(arm.n), xtol=1e-15, ftol=1e-15, gtol=1e-15).x
        # the normal equations (JᵀJ + μ²I) x = Jᵀv are solved to ~cond·ε; J's σ are O(0.01–1)
        assert np.allclose(cmd.qdot, ref, atol=1e-8 * max(1.0, np.abs(ref).max()))

    check()


@pytest.mark.parametrize('mount', ['eye_in_hand', 'eye_to_hand'])
def test_commanded_joints_produce_the_twist(mount):
    """Check: applying q̇ for a short time moves the camera (relative to the target) by v dt."""
    arm = ur5e()
    q = np.array([0.3, -1.6, 1.7, -1.4, -1.5, 0.4])
    bTc = arm.fk(q) @ make_pose(np.eye(3), [0, 0, 0.05]) @ inv(make_pose(np.eye(3), [0, 0, 0.5]))
    sim = SimulatedArm(arm, q, mount, eTc=HAND_EYE, bTc=bTc)
    step = TwistToJoints(arm, mount, eTc=HAND_EYE, bTc=bTc)
    v = np.array([0.02, -0.01, 0.03, 0.05, -0.04, 0.08])
    cmd = step.command(q, v)
    T0 = sim.pose
    dt = 1e-4
    T1 = sim.step(cmd.qdot, dt)
    moved = log_se3(inv(T0) @ T1) / dt          # the camera's body twist in the target frame
    assert np.allclose(moved, v, atol=1e-5)
    assert not np.allclose(-moved, v, atol=1e-3)  # a sign error would be seen


def test_eye_to_hand_is_the_opposite_motion_of_the_target():
    """Check: eye-to-hand J_c is −Ad(cTe) eJe, the target's motion seen from a fixed camera."""
    arm = ur5e()
    q = np.array([0.3, -1.6, 1.7, -1.4, -1.5, 0.4])
    bTc = make_pose(rotx(np.pi), [-0.3, 0.2, 1.0])
    step = TwistToJoints(arm, 'eye_to_hand', bTc=bTc)
    qd = np.array([0.1, -0.2, 0.3, 0.1, 0.2, -0.1])
    h = 1e-6
    # cTo(q) with the target at the flange: the camera's pose relative to it is oTc = bTe⁻¹ bTc
    oTc = [inv(arm.fk(q + s * h * qd)) @ bTc for s in (-1, 1)]
    vc = log_se3(inv(oTc[0]) @ oTc[1]) / (2 * h)
    assert np.allclose(step.camera_jacobian(q) @ qd, vc, atol=1e-6)


def test_damping_switches_on_near_a_singularity_and_is_reported():
    """Check: μ is 0 far from singularities and grows as σ_min falls below ε (wrist)."""
    arm = ur5e()
    step = TwistToJoints(arm, 'eye_in_hand', eTc=HAND_EYE, sigma_threshold=0.05, damping_max=0.1)
    far = step.command([0.0, -1.9, 1.9, -1.57, -1.57, 0.0], np.full(6, 0.01))
    assert far.damping == 0.0 and far.sigma_min > 0.05
    # wrist 2 at 0 aligns the wrist-1 and wrist-3 axes: rank 5
    sing = step.command([0.0, -1.9, 1.9, -1.57, 0.0, 0.0], np.full(6, 0.01))
    assert sing.sigma_min < 1e-10
    assert np.isclose(sing.damping, 0.1)
    assert np.isfinite(sing.qdot).all() and np.abs(sing.qdot).max() < 10.0
    near = step.command([0.0, -1.9, 1.9, -1.57, 0.02, 0.0], np.full(6, 0.01))
    assert 0 < near.damping < 0.1


def test_velocity_limits_scale_the_whole_command():
    """Check: a command over the limits is scaled by one factor (its direction kept)."""
    qd_max = np.array([1.0, 2.0, 1.0])
    out, s = scale_to_limits(np.array([3.0, -1.0, 0.5]), qd_max)
    assert np.isclose(s, 1 / 3) and np.allclose(out, [1.0, -1 / 3, 0.5 / 3])
    out, s = scale_to_limits(np.array([0.5, -1.0, 0.5]), qd_max)
    assert s == 1.0 and np.allclose(out, [0.5, -1.0, 0.5])
    arm = panda()
    step = TwistToJoints(arm, 'eye_in_hand', eTc=HAND_EYE)
    q = (arm.q_min + arm.q_max) / 2
    big = step.command(q, np.array([2.0, 0, 0, 0, 0, 3.0]))
    assert np.all(np.abs(big.qdot) <= arm.qd_max * (1 + 1e-12))
    assert big.scale < 1
    assert np.allclose(big.qdot, big.scale * (big.qdot_task + big.qdot_secondary))


@pytest.mark.parametrize('q, match', [
    ([0, 0, np.nan, 0, 0, 0], 'finite'),
    ([0, 0, 0, 0, 0], 'must have 6 values'),
    ([0] * 7, 'must have 6 values'),
])
def test_bad_joints_give_a_clear_error_and_a_zero_command(q, match):
    """Check: NaN joints or a wrong-length vector → zero command with the reason."""
    step = TwistToJoints(ur5e(), 'eye_in_hand', eTc=HAND_EYE)
    cmd = step.command(q, np.full(6, 0.01))
    assert not cmd.ok and match in cmd.error
    assert cmd.qdot.shape == (6,) and not cmd.qdot.any()


def test_bad_twists_give_a_zero_command():
    """Check: a NaN or short twist → zero command."""
    step = TwistToJoints(ur5e(), 'eye_in_hand', eTc=HAND_EYE)
    for tw in ([np.nan] * 6, [0.1] * 5):
        cmd = step.command(np.zeros(6), tw)
        assert not cmd.ok and 'twist' in cmd.error and not cmd.qdot.any()


def test_invalid_or_unreachable_hand_eye_is_refused_and_keeps_the_previous_one():
    """Check: a non-rigid, NaN or far-away eTc is refused with a clear error."""
    arm = ur5e()
    step = TwistToJoints(arm, 'eye_in_hand', eTc=HAND_EYE)
    before = step.cTe.copy()
    shear = np.eye(4)
    shear[0, 1] = 0.5
    far = make_pose(np.eye(3), [0.0, 0.0, 50.0])     # 50 m: millimetres given as metres
    nan = np.eye(4)
    nan[0, 3] = np.nan
    for bad, match in ((shear, 'not a rigid'), (far, 'not a reachable mount'),
                       (nan, 'finite'), (np.eye(3), '4x4')):
        with pytest.raises(ValueError, match=match):
            step.set_hand_eye(bad)
        with pytest.raises(ValueError, match=match):
            TwistToJoints(arm, 'eye_in_hand', eTc=bad)
    assert np.array_equal(step.cTe, before)
    with pytest.raises(ValueError, match='bTc'):
        TwistToJoints(arm, 'eye_to_hand')
    with pytest.raises(ValueError, match='mount'):
        TwistToJoints(arm, 'on_the_table')


def test_dls_projector_is_the_exact_null_space():
    """Check: P = I − J⁺J is idempotent and J P = 0 for the redundant arm."""
    arm = panda()
    J = arm.jacobian((arm.q_min + arm.q_max) / 2)
    _, _, _, P = damped_least_squares(J, np.zeros(6), 0.0, 0.0)
    assert np.allclose(J @ P, 0, atol=1e-12) and np.allclose(P @ P, P, atol=1e-12)
    assert np.isclose(np.trace(P), 1.0)


def test_a_task_that_leaves_camera_dof_free_lends_them_to_the_secondary_task():
    """Check: with L of rank 3, the 6-DOF UR5e's joint-limit task moves and L J_c q̇ is kept."""
    from vs_ros.core.arm.joint_limits import IterativeAvoidance
    arm = ur5e()
    step = TwistToJoints(arm, 'eye_in_hand', eTc=HAND_EYE,
                         avoidance=IterativeAvoidance(arm.q_min, arm.q_max))
    q = np.array([0.0, -1.9, 3.05, -1.57, -1.57, 0.0])     # elbow 0.09 rad from its limit π
    L = np.hstack([np.eye(3), np.zeros((3, 3))])           # controls v only (3 DOF)
    J = step.camera_jacobian(q)
    # a twist whose joint motion drives the elbow up, toward its limit
    v = J @ np.array([0.0, 0.0, 0.05, 0.0, 0.0, 0.0])
    plain = step.command(q, v)
    assert not plain.qdot_secondary.any()      # 6-DOF arm, 6-DOF twist: no null space
    free = step.command(q, v, task_matrix=L)
    assert free.qdot_secondary[2] < 0          # the elbow is pushed back
    assert np.allclose(L @ J @ free.qdot_secondary, 0, atol=1e-12)   # L's rows untouched
    bad = step.command(q, v, task_matrix=np.ones((3, 5)))
    assert not bad.ok and 'task_matrix' in bad.error and not bad.qdot.any()
