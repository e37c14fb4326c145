"""
``value_and_matrix``: the per-point families' one-pass ``(s, L)`` (the nodes' fast path).

For every per-point family on the sphere it equals ``from_sphere`` then
``interaction_matrix`` — in plain Python up to ``_PY_POINTS`` points, in numpy
beyond — and a singular configuration raises what the two methods raise.
"""

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.features import points as fp
from vs_ros.core.features.base import FeatureError, SingularConfiguration

FAMILIES = {
    'point_sphere': lambda n: fp.PointsSphere(n),
    'point_spherical': lambda n: fp.PointsSpherical(n),
    'point_spherical_cartesian': lambda n: fp.PointsSphericalCartesian(n),
    'point_catadioptric': lambda n: fp.PointsCatadioptric(n, 0.8),
    'point_catadioptric_0': lambda n: fp.PointsCatadioptric(n, 0.0),
    'point_cylindrical': lambda n: fp.PointsCylindrical(n),
}


def _points(rng, n):
    P = rng.uniform([-0.6, -0.6, 0.3], [0.6, 0.6, 2.0], (n, 3))
    return P, P / np.linalg.norm(P, axis=1, keepdims=True)


@settings(max_examples=120, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), family=st.sampled_from(sorted(FAMILIES)),
       n=st.sampled_from([1, 4, fp._PY_POINTS, fp._PY_POINTS + 1, 30]))
def test_one_pass_equals_value_then_matrix(seed, family, n):
    rng = np.random.default_rng(seed)
    P, ps = _points(rng, n)
    f = FAMILIES[family](n)
    est = P[:, 2] if family == 'point_cylindrical' else np.linalg.norm(P, axis=1)
    s_ref = f.from_sphere(ps)
    L_ref = f.interaction_matrix(s_ref, est)
    s, L = f.value_and_matrix(ps, est)
    assert s.shape == s_ref.shape and L.shape == L_ref.shape
    # the two-method path goes back from s to p_s (the chart's inverse): ~1e-16 apart
    np.testing.assert_allclose(s, s_ref, rtol=0, atol=1e-13)
    np.testing.assert_allclose(L, L_ref, rtol=1e-12, atol=1e-12)
    # a scalar estimate is broadcast as by interaction_matrix
    np.testing.assert_allclose(f.value_and_matrix(ps, 0.7)[1], f.interaction_matrix(s_ref, 0.7),
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize('n', [4, 20])
def test_one_pass_raises_what_the_two_methods_raise(n):
    _, ps = _points(np.random.default_rng(1), n)
    pole = ps.copy()
    pole[1] = [0.0, 0.0, 1.0]                 # (φ, θ) undefined; ρ = 0 for cylindrical
    for f in (fp.PointsSpherical(n), fp.PointsCylindrical(n)):
        with pytest.raises(SingularConfiguration):
            f.from_sphere(pole)
        with pytest.raises(SingularConfiguration):
            f.value_and_matrix(pole, 1.0)
    side = ps.copy()
    side[2] = [0.0, 1.0, 0.0]                 # p_sx = p_sz = 0: the Cartesian chart's hole
    with pytest.raises(SingularConfiguration):
        fp.PointsSphericalCartesian(n).value_and_matrix(side, 1.0)
    back = ps.copy()
    back[0] = [0.0, 0.6, -0.8]                # a ray behind the camera (ξ = 0 sees none)
    with pytest.raises(FeatureError, match='field of view'):
        fp.PointsCatadioptric(n, 0.0).value_and_matrix(back, 1.0)
    with pytest.raises(FeatureError, match='p_sz <= 0'):
        fp.PointsCylindrical(n).value_and_matrix(back, 1.0)
    f = fp.PointsSphere(n)
    with pytest.raises(FeatureError, match='unit vectors'):
        f.value_and_matrix(ps * 2.0, 1.0)
    with pytest.raises(FeatureError, match='NaN'):
        f.value_and_matrix(np.where(np.arange(n)[:, None] == 0, np.nan, ps), 1.0)
    with pytest.raises(FeatureError, match='distances'):
        f.value_and_matrix(ps, -1.0)
    with pytest.raises(FeatureError, match='distances'):
        f.value_and_matrix(ps, np.ones(n + 1))
    with pytest.raises(FeatureError, match=f'expected {n} points'):
        f.value_and_matrix(ps[:-1], 1.0)
