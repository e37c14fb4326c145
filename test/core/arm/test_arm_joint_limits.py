"""The joint-limit secondary tasks: activation, direction, null space."""

import numpy as np
import pytest

from vs_ros.core.arm.joint_limits import (
    activation_thresholds, GradientProjection, IterativeAvoidance, null_space_projector)
from vs_ros.core.arm.models import panda


def _setup():
    arm = panda()
    q = (arm.q_min + arm.q_max) / 2
    J = arm.jacobian(q)
    P = null_space_projector(J, np.linalg.pinv(J))
    return arm, q, J, P


def test_thresholds_are_viSP_s():
    """Check: q_l0 = q_min + ρΔ, q_l1 = q_l0 − ρρ₁Δ (and mirrored at q_max)."""
    l0n, l0x, l1n, l1x = activation_thresholds([0.0], [10.0], 0.1, 0.3)
    assert np.allclose([l0n[0], l0x[0], l1n[0], l1x[0]], [1.0, 9.0, 0.7, 9.3])


@pytest.mark.parametrize('task', [IterativeAvoidance, GradientProjection])
def test_no_secondary_motion_inside_the_thresholds(task):
    """Check: at mid-range the secondary task is zero."""
    arm, q, J, P = _setup()
    t = task(arm.q_min, arm.q_max)
    assert not t.velocity(q, np.ones(7) * 0.1, P).any()


@pytest.mark.parametrize('task', [IterativeAvoidance, GradientProjection])
def test_near_a_limit_the_joint_is_pushed_back_within_the_null_space(task):
    """Check: joint 1 near q_max moving up: q̇₂ moves it down and leaves the main task alone."""
    arm, q, J, P = _setup()
    q = q.copy()
    q[0] = arm.q_max[0] - 0.02 * (arm.q_max[0] - arm.q_min[0])     # past l1: fully active
    J = arm.jacobian(q)
    P = null_space_projector(J, np.linalg.pinv(J))
    qd1 = np.zeros(7)
    qd1[0] = 0.05
    q2 = task(arm.q_min, arm.q_max).velocity(q, qd1, P)
    assert q2[0] < 0
    assert np.allclose(J @ q2, 0, atol=1e-12)


def test_iterative_scheme_reverses_the_main_task_motion_by_lambda_tune():
    """Check: fully active, q̇₁ᵢ + q̇₂ᵢ = −λ_tune q̇₁ᵢ (Chaumette–Marchand: cancel, reverse)."""
    arm, q, J, P = _setup()
    q = q.copy()
    q[0] = arm.q_max[0] - 0.02 * (arm.q_max[0] - arm.q_min[0])
    J = arm.jacobian(q)
    P = null_space_projector(J, np.linalg.pinv(J))
    qd1 = np.zeros(7)
    qd1[0] = 0.3 * P[0, 0]              # b = |q̇₁ᵢ| / |Pᵢᵢ| = 0.3 < 1: applied
    q2 = IterativeAvoidance(arm.q_min, arm.q_max, lambda_tune=0.7).velocity(q, qd1, P)
    assert np.isclose(qd1[0] + q2[0], -0.7 * qd1[0])


def test_parameters_are_validated():
    """Check: thresholds out of range are refused."""
    arm = panda()
    for kw in ({'rho': 0.0}, {'rho': 0.6}, {'rho1': 1.5}, {'lambda_tune': -0.1}):
        with pytest.raises(ValueError):
            IterativeAvoidance(arm.q_min, arm.q_max, **kw)
    with pytest.raises(ValueError, match='gain'):
        GradientProjection(arm.q_min, arm.q_max, gain=0.0)


def test_visp_gate_skips_a_joint_the_null_space_barely_moves():
    """Check: max_ratio=1 (ViSP) leaves a joint with b ≥ 1 alone; the paper's form does not."""
    arm, q, J, P = _setup()
    q = q.copy()
    q[0] = arm.q_max[0] - 0.02 * (arm.q_max[0] - arm.q_min[0])
    J = arm.jacobian(q)
    P = null_space_projector(J, np.linalg.pinv(J))
    qd1 = np.zeros(7)
    qd1[0] = 2.0 * P[0, 0]              # b = 2
    gated = IterativeAvoidance(arm.q_min, arm.q_max, max_ratio=1.0).velocity(q, qd1, P)
    assert not gated.any()
    full = IterativeAvoidance(arm.q_min, arm.q_max).velocity(q, qd1, P)
    assert np.isclose(qd1[0] + full[0], -0.7 * qd1[0])
