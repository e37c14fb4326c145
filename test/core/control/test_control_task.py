"""The VisualServoTask object: laws, DOF subsets, saturation, status."""

import numpy as np
import pytest

from vs_ros.core.control.gains import AdaptiveGain
from vs_ros.core.control.monitor import MonitorConfig
from vs_ros.core.control.saturation import TwistLimits
from vs_ros.core.control.status import ServoStatus
from vs_ros.core.control.task import parse_dof, VisualServoTask
from vs_ros.core.features.points import PointsXY

P = np.array([[-.5, -.5, 3], [.5, -.5, 3], [.5, .5, 3], [-.5, .5, 3.]])
F = PointsXY(4)
S = F.from_geometry(P)
L = F.interaction_matrix(S, P[:, 2])


def test_current_law_matches_ibvs_formula():
    e = np.linspace(-0.01, 0.01, 8)
    r = VisualServoTask(0.2, 'current').compute(e, L)
    np.testing.assert_allclose(r.twist, -0.2 * np.linalg.pinv(L) @ e, atol=1e-12)
    assert r.rank == 6 and r.cond == pytest.approx(np.linalg.cond(L))
    assert r.status is ServoStatus.RUNNING


def test_desired_and_constant_inverse():
    e = np.linspace(-0.01, 0.01, 8)
    r = VisualServoTask(0.2, 'desired', L_star=L).compute(e)
    np.testing.assert_allclose(r.twist, -0.2 * np.linalg.pinv(L) @ e, atol=1e-12)
    C = np.random.default_rng(0).standard_normal((6, 8))
    r = VisualServoTask(0.5, inverse=C).compute(e)
    np.testing.assert_allclose(r.twist, -0.5 * C @ e)


def test_adaptive_gain_used():
    e = np.full(8, 0.1)
    g = AdaptiveGain(2.0, 0.5, 1.0)
    r = VisualServoTask(g, 'current').compute(e, L)
    assert r.gain == pytest.approx(g(np.linalg.norm(e)))


def test_saturation_in_task_keeps_direction():
    e = np.full(8, 1.0)
    free = VisualServoTask(1.0, 'current').compute(e, L).twist
    r = VisualServoTask(1.0, 'current', limits=TwistLimits(0.01, 0.01)).compute(e, L)
    assert r.saturation < 1
    np.testing.assert_allclose(r.twist, r.saturation * free)


def test_subset_of_dof():
    e = np.linspace(-0.01, 0.01, 8)
    r = VisualServoTask(0.2, 'current', dof=['vz', 'wz']).compute(e, L)
    assert np.count_nonzero(r.twist[[0, 1, 3, 4]]) == 0
    np.testing.assert_allclose(r.twist[[2, 5]], -0.2 * np.linalg.pinv(L[:, [2, 5]]) @ e)
    np.testing.assert_array_equal(parse_dof(np.array([1, 0, 0, 0, 0, 1], bool)), [0, 5])
    with pytest.raises(ValueError):
        parse_dof(['vq'])


def test_status_numerical_error_singular_and_converged():
    t = VisualServoTask(0.2, 'current')
    r = t.compute(np.full(8, np.nan), L)
    assert r.status is ServoStatus.NUMERICAL_ERROR and not r.twist.any()
    Ls = L.copy()
    Ls[:, 5] = 0.0
    assert t.compute(np.full(8, 0.1), Ls).status is ServoStatus.SINGULAR
    t = VisualServoTask(0.2, 'current', monitor=MonitorConfig(tolerance=1e-3))
    assert t.compute(np.full(8, 1e-5), L).status is ServoStatus.CONVERGED


def test_bad_shapes_raise():
    with pytest.raises(ValueError):
        VisualServoTask(0.2, 'current').compute(np.zeros(8), L[:6])
    with pytest.raises(ValueError):
        VisualServoTask(0.2, 'desired').compute(np.zeros(8))
    with pytest.raises(ValueError):
        VisualServoTask(0.2, inverse=np.zeros((5, 8)))


def test_smooth_start_in_task():
    t = VisualServoTask(0.2, 'current', smooth_start=0.5)
    e = np.linspace(-0.01, 0.01, 8)
    assert np.allclose(t.compute(e, L).twist, 0.0)
    assert not np.allclose(t.compute(e, L).twist, 0.0)
