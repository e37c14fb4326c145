"""Status detection of the servo monitor."""

import math

import numpy as np
import pytest

from vs_ros.core.control.monitor import MonitorConfig, ServoMonitor
from vs_ros.core.control.status import ServoStatus


def test_converged_below_tolerance():
    m = ServoMonitor(tolerance=1e-3)
    assert m.update(1.0) is ServoStatus.RUNNING
    assert m.update(1e-4) is ServoStatus.CONVERGED
    assert ServoStatus.CONVERGED.success and ServoStatus.CONVERGED.terminal
    assert not ServoStatus.RUNNING.terminal


def test_nan_is_numerical_error():
    assert ServoMonitor().update(math.nan) is ServoStatus.NUMERICAL_ERROR


def test_camera_through_plane_and_runaway():
    m = ServoMonitor(min_depth=0.0, max_depth=100.0)
    assert m.update(1.0, depths=np.array([1.0, 2.0])) is ServoStatus.RUNNING
    assert m.update(1.0, depths=np.array([1.0, -0.1])) is ServoStatus.CAMERA_THROUGH_PLANE
    m.reset()
    assert m.update(1.0, depths=np.array([1.0, 200.0])) is ServoStatus.DIVERGED


def test_out_of_view_and_lost_features():
    m = ServoMonitor()
    assert m.update(1.0, in_view=np.array([True, False])) is ServoStatus.OUT_OF_VIEW
    assert m.update(1.0, features_valid=False) is ServoStatus.FEATURES_LOST


def test_divergence_by_factor():
    m = ServoMonitor(divergence_factor=10.0)
    assert m.update(1.0) is ServoStatus.RUNNING
    assert m.update(5.0) is ServoStatus.RUNNING
    assert m.update(11.0) is ServoStatus.DIVERGED


def test_stall_iteration_and_time_limits():
    m = ServoMonitor(stall_window=5, divergence_factor=None)
    statuses = [m.update(1.0) for _ in range(6)]
    assert statuses[-1] is ServoStatus.STALLED
    m = ServoMonitor(max_iterations=3)
    assert [m.update(1.0 / (k + 1)) for k in range(3)][-1] is ServoStatus.ITERATION_LIMIT
    m = ServoMonitor(max_time=1.0)
    assert m.update(1.0, time=0.5) is ServoStatus.RUNNING
    assert m.update(0.9, time=1.5) is ServoStatus.TIME_LIMIT


def test_singular_and_config_validation():
    assert ServoMonitor().update(1.0, rank_deficient=True) is ServoStatus.SINGULAR
    with pytest.raises(ValueError):
        MonitorConfig(divergence_factor=0.5)
    with pytest.raises(ValueError):
        ServoMonitor(MonitorConfig(), tolerance=1.0)
