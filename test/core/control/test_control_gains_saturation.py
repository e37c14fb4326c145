"""Gains (constant, ViSP adaptive) and direction-preserving saturation."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.control.gains import AdaptiveGain, as_gain, ConstantGain
from vs_ros.core.control.saturation import (saturate_twist, saturation_factor, SmoothStart,
                                            TwistLimits)


def test_adaptive_gain_endpoints_and_slope():
    g = AdaptiveGain(4.0, 0.4, 30.0)
    assert g(0.0) == pytest.approx(4.0)
    assert g(1e6) == pytest.approx(0.4)
    h = 1e-7
    assert (g(h) - g(0.0)) / h == pytest.approx(-30.0, rel=1e-5)


@settings(max_examples=50, deadline=None)
@given(st.floats(0, 100), st.floats(0, 100))
def test_adaptive_gain_decreases_between_its_limits(x, y):
    g = AdaptiveGain(2.0, 0.5, 3.0)
    lo, hi = sorted((x, y))
    assert 0.5 <= g(hi) <= g(lo) <= 2.0


def test_gain_validation():
    with pytest.raises(ValueError):
        AdaptiveGain(0.5, 1.0, 1.0)
    with pytest.raises(ValueError):
        ConstantGain(0.0)
    with pytest.raises(ValueError):
        ConstantGain(1.0)(math.nan)
    assert as_gain(0.3)(5.0) == 0.3


twists = st.lists(st.floats(-10, 10), min_size=6, max_size=6).map(np.array)


@settings(max_examples=80, deadline=None)
@given(twists, st.floats(0.01, 5), st.floats(0.01, 5))
def test_saturation_keeps_direction_and_limits(t, vmax, wmax):
    out = saturate_twist(t, vmax, wmax)
    assert np.linalg.norm(out[:3]) <= vmax * (1 + 1e-12)
    assert np.linalg.norm(out[3:]) <= wmax * (1 + 1e-12)
    k = saturation_factor(t, vmax, wmax)
    assert 0 < k <= 1
    np.testing.assert_allclose(out, k * t, atol=1e-12)   # same direction, one factor
    if np.linalg.norm(t[:3]) <= vmax and np.linalg.norm(t[3:]) <= wmax:
        np.testing.assert_array_equal(out, t)


def test_saturation_scales_whole_twist_by_the_tighter_limit():
    t = np.array([2.0, 0, 0, 0, 0, 0.5])
    out = TwistLimits(max_linear=1.0, max_angular=1.0)(t)
    np.testing.assert_allclose(out, t / 2)
    with pytest.raises(ValueError):
        saturate_twist(np.array([np.nan] * 6), 1, 1)
    with pytest.raises(ValueError):
        TwistLimits(max_linear=-1)


def test_smooth_start_starts_at_zero_and_joins_the_law():
    ss = SmoothStart(mu=2.0)
    v = np.array([1.0, 0, 0, 0, 0, 1.0])
    np.testing.assert_allclose(ss(v, 0.0), 0.0)
    np.testing.assert_allclose(ss(v, 0.5), v * (1 - math.exp(-1.0)))
    np.testing.assert_allclose(ss(v, 20.0), v, atol=1e-12)
    ss.reset()
    np.testing.assert_allclose(ss(2 * v, 0.0), 0.0)
