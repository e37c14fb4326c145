"""FK and the geometric Jacobian of the shipped arms against finite differences of the FK."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.arm.kinematics import SerialArm
from vs_ros.core.arm.models import ARM_MODELS, make_arm, panda, ur5e
from vs_ros.core.geometry.se3 import log_so3

MODELS = sorted(ARM_MODELS)


def _configs(name):
    arm = make_arm(name)
    return st.lists(st.floats(0.0, 1.0), min_size=arm.n, max_size=arm.n).map(
        lambda u: arm.q_min + np.array(u) * (arm.q_max - arm.q_min))


def _fd_jacobian(arm, q, h=1e-6):
    """Central differences of FK: position rows, and ω from log(R(q−h)ᵀ R(q+h)) / 2h."""
    J = np.zeros((6, arm.n))
    for i in range(arm.n):
        dq = np.zeros(arm.n)
        dq[i] = h
        Tp, Tm = arm.fk(q + dq), arm.fk(q - dq)
        J[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        # base-frame angular velocity: Ṙ Rᵀ = [ω]×  →  log(R₊ R₋ᵀ) / 2h
        J[3:, i] = log_so3(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)
    return J


@pytest.mark.parametrize('name', MODELS)
def test_jacobian_matches_finite_differences_of_fk(name):
    """Check: bJe equals central differences of the FK over random joint configurations."""
    arm = make_arm(name)

    @settings(max_examples=40, deadline=None)
    @given(_configs(name))
    def check(q):
        J = arm.jacobian(q)
        # central differences: error O(h²)·|d³T| + round-off ε/h ≈ 1e-10 for metre-size links
        assert np.allclose(J, _fd_jacobian(arm, q), atol=1e-7)

    check()


@pytest.mark.parametrize('name', MODELS)
def test_flange_jacobian_is_the_base_one_rotated(name):
    """Check: eJe rotates both blocks of bJe by bReᵀ, and predicts the flange's body twist."""
    arm = make_arm(name)
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = rng.uniform(arm.q_min, arm.q_max)
        R = arm.fk(q)[:3, :3]
        bJ, eJ = arm.jacobian(q), arm.jacobian(q, frame='flange')
        assert np.allclose(eJ[:3], R.T @ bJ[:3], atol=1e-12)
        assert np.allclose(eJ[3:], R.T @ bJ[3:], atol=1e-12)
        # body twist by central differences in the flange frame at q:
        # (bTe(q)⁻¹ bTe(q + h q̇) − bTe(q)⁻¹ bTe(q − h q̇)) / 2h, rotation part through log
        qd = rng.normal(size=arm.n)
        h = 1e-6
        Ti = np.linalg.inv(arm.fk(q))
        Dp, Dm = Ti @ arm.fk(q + h * qd), Ti @ arm.fk(q - h * qd)
        v = (Dp[:3, 3] - Dm[:3, 3]) / (2 * h)
        w = (log_so3(Dp[:3, :3]) - log_so3(Dm[:3, :3])) / (2 * h)
        assert np.allclose(eJ @ qd, np.r_[v, w], atol=1e-7)
        # the opposite sign is far off: the check sees a sign error
        assert not np.allclose(-eJ @ qd, np.r_[v, w], atol=1e-2)


def test_published_zero_poses():
    """Check: the flange at q = 0 is where the published tables put it."""
    # UR5e: x = a2 + a3, y = −(d4 + d6), z = d1 − d5 (standard DH, tool0)
    T = ur5e().fk(np.zeros(6))
    assert np.allclose(T[:3, 3], [-0.425 - 0.3922, -(0.1333 + 0.0996), 0.1625 - 0.0997],
                       atol=1e-12)
    # Panda: flange 0.088 m forward, 0.333 + 0.316 + 0.384 − 0.107 m up, pointing down
    T = panda().fk(np.zeros(7))
    assert np.allclose(T[:3, 3], [0.088, 0.0, 0.926], atol=1e-12)
    assert np.allclose(T[:3, 2], [0.0, 0.0, -1.0], atol=1e-12)


def test_published_limits():
    """Check: the shipped limits are the manufacturers' (a spot check per arm)."""
    u, p = ur5e(), panda()
    assert np.allclose(u.q_max, [2 * np.pi, 2 * np.pi, np.pi, 2 * np.pi, 2 * np.pi, 2 * np.pi])
    assert np.allclose(u.qd_max, np.pi)
    assert p.q_min[3] == -3.0718 and p.q_max[3] == -0.0698
    assert p.q_min[5] == -0.0175 and p.q_max[5] == 3.7525
    assert np.allclose(p.qd_max, [2.175] * 4 + [2.61] * 3)


def test_standard_and_modified_dh_agree_on_the_same_arm():
    """Check: a planar 2R arm gives the same FK in both conventions (tables shifted by one row)."""
    std = SerialArm('2r', [[0.5, 0, 0, 0], [0.3, 0, 0, 0]], 'standard',
                    [-3, -3], [3, 3], [1, 1])
    flange = np.eye(4)
    flange[0, 3] = 0.3
    mod = SerialArm('2r', [[0.0, 0, 0, 0], [0.5, 0, 0, 0]], 'modified',
                    [-3, -3], [3, 3], [1, 1], flange=flange)
    for q in ([0.3, -0.7], [1.2, 0.4], [-2.0, 2.5]):
        assert np.allclose(std.fk(q), mod.fk(q), atol=1e-12)
        x = 0.5 * np.cos(q[0]) + 0.3 * np.cos(q[0] + q[1])
        assert np.isclose(std.fk(q)[0, 3], x)
        assert np.allclose(std.jacobian(q), mod.jacobian(q), atol=1e-12)


@pytest.mark.parametrize('bad, match', [
    (np.zeros(5), 'must have 6 values'),
    (np.zeros(7), 'must have 6 values'),
    (np.array([0, 0, np.nan, 0, 0, 0]), 'finite'),
    (np.zeros((2, 3)), 'must have 6 values'),
])
def test_bad_joint_vectors_are_refused(bad, match):
    """Check: a joint vector of the wrong length or with NaN is a clear ValueError."""
    with pytest.raises(ValueError, match=match):
        ur5e().fk(bad)
    with pytest.raises(ValueError, match=match):
        ur5e().jacobian(bad)


def test_bad_descriptions_are_refused():
    """Check: an inconsistent DH table or limits are refused at construction."""
    with pytest.raises(ValueError, match='q_min must be below'):
        SerialArm('x', [[0, 0, 1, 0]], 'standard', [1], [0], [1])
    with pytest.raises(ValueError, match='qd_max'):
        SerialArm('x', [[0, 0, 1, 0]], 'standard', [-1], [1], [0])
    with pytest.raises(ValueError, match='convention'):
        SerialArm('x', [[0, 0, 1, 0]], 'craig', [-1], [1], [1])
    with pytest.raises(ValueError, match='unknown arm model'):
        make_arm('kuka')


def test_nearest_limit_is_relative_to_the_range():
    """Check: the nearest joint is judged by its margin over its range."""
    p = panda()
    q = (p.q_min + p.q_max) / 2
    q[3] = p.q_max[3] - 0.1        # joint 4: range 3.0 rad, margin 0.1 → 3.3 %
    q[0] = p.q_max[0] - 0.15       # joint 1: range 5.8 rad, margin 0.15 → 2.6 %
    j, m, f = p.nearest_limit(q)
    assert j == 0 and np.isclose(m, 0.15) and np.isclose(f, 0.15 / (2 * 2.8973))
