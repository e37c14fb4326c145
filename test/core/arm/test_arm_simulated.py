"""The kinematic arm simulator: exact joint integration, limits enforced and reported."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.arm.models import panda, ur5e
from vs_ros.core.arm.scenarios import HAND_EYE, TARGET_ON_FLANGE
from vs_ros.core.arm.simulated import SimulatedArm
from vs_ros.core.geometry.se3 import inv, make_pose, rotx


def test_a_joint_that_reaches_its_limit_stops_there_and_it_is_reported():
    """Check: joint 4 of the Panda driven up stops at q_max and the hit is recorded."""
    arm = panda()
    q0 = (arm.q_min + arm.q_max) / 2
    sim = SimulatedArm(arm, q0, eTc=HAND_EYE)
    qd = np.zeros(7)
    qd[3] = 1.0
    for _ in range(3):
        sim.step(qd, 1.0)
    assert sim.q[3] == arm.q_max[3]
    assert sim.at_limit[3] and sim.at_limit.sum() == 1
    assert sim.limit_hits[0] == (2, 3, 'max')
    assert sim.qdot[3] == 0.0           # sitting on the limit: no motion applied
    assert sim.min_margin[0] == 3 and sim.min_margin[1] == 0.0


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2 ** 31 - 1))
def test_limits_are_never_exceeded_in_a_run(seed):
    """Check: random large joint velocities for 50 steps never leave [q_min, q_max]."""
    arm = panda()
    rng = np.random.default_rng(seed)
    sim = SimulatedArm(arm, rng.uniform(arm.q_min, arm.q_max), eTc=HAND_EYE)
    for _ in range(50):
        sim.step(rng.normal(0, 3, 7), rng.uniform(0.01, 1.0))
        q = sim.q
        assert np.all(q >= arm.q_min) and np.all(q <= arm.q_max)
        assert np.all(np.abs(sim.qdot) <= arm.qd_max * (1 + 1e-12))


def test_velocity_limits_scale_the_whole_command_in_the_simulator():
    """Check: a too-fast command keeps its direction in joint space."""
    arm = ur5e()
    sim = SimulatedArm(arm, np.zeros(6), eTc=HAND_EYE)
    qd = np.array([2 * np.pi, np.pi, 0.0, 0.0, 0.0, 0.0])
    sim.step(qd, 0.01)
    assert np.allclose(sim.qdot, qd / 2)


def test_the_camera_follows_the_mount():
    """Check: oTc = oTb bTe eTc (eye-in-hand) and (bTe eTo)⁻¹ bTc (eye-to-hand)."""
    arm = ur5e()
    q = np.array([0.2, -1.5, 1.4, -1.2, -1.6, 0.3])
    oTb = make_pose(rotx(0.3), [0.1, 0.2, -0.4])
    sim = SimulatedArm(arm, q, 'eye_in_hand', eTc=HAND_EYE, oTb=oTb)
    assert np.allclose(sim.pose, oTb @ arm.fk(q) @ HAND_EYE)
    bTc = make_pose(rotx(np.pi), [0.3, 0.0, 1.0])
    sim = SimulatedArm(arm, q, 'eye_to_hand', bTc=bTc, eTo=TARGET_ON_FLANGE)
    assert np.allclose(sim.pose, inv(arm.fk(q) @ TARGET_ON_FLANGE) @ bTc)
    assert np.allclose(sim.camera_pose_in_base(), bTc)


def test_bad_input_is_refused_and_leaves_the_state_unchanged():
    """Check: NaN or wrong-length joint velocities, a bad dt, a start outside the limits."""
    arm = ur5e()
    sim = SimulatedArm(arm, np.zeros(6), eTc=HAND_EYE)
    q = sim.q
    for bad, match in (([np.nan] * 6, 'finite'), ([0.1] * 5, 'must have 6 values')):
        with pytest.raises(ValueError, match=match):
            sim.step(bad, 0.1)
    with pytest.raises(ValueError, match='dt'):
        sim.step(np.zeros(6), -1.0)
    assert np.array_equal(sim.q, q) and sim.steps == 0
    with pytest.raises(ValueError, match='outside the joint limits at elbow_joint'):
        SimulatedArm(arm, [0, 0, 4.0, 0, 0, 0], eTc=HAND_EYE)
    with pytest.raises(ValueError, match='reachable'):
        SimulatedArm(arm, np.zeros(6), eTc=make_pose(np.eye(3), [0, 0, 100.0]))
