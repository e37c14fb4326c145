"""2-D similarity fit and application: exact on exact data, the scalar path equal to numpy's."""

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.vision import similarity
from vs_ros.core.vision.similarity import apply_similarity, fit_similarity, IDENTITY


def _numpy_path(monkeypatch):
    monkeypatch.setattr(similarity, 'SCALAR_MAX', -1)


def _case(seed, n):
    rng = np.random.default_rng(seed)
    src = rng.uniform(-50, 700, (n, 2))
    a = complex(*rng.uniform(-2, 2, 2))
    t = complex(*rng.uniform(-300, 300, 2))
    return src, a, t


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), n=st.integers(2, 20))
def test_fit_recovers_an_exact_similarity_on_both_paths(seed, n):
    src, a, t = _case(seed, n)
    if abs(a) < 1e-3:
        a = 1.0 + 0.5j
    z = a * (src[:, 0] + 1j * src[:, 1]) + t
    dst = np.stack([z.real, z.imag], axis=1)
    fa, ft = fit_similarity(src, dst)
    assert abs(fa - a) <= 1e-9 * abs(a)
    assert abs(ft - t) <= 1e-9 * (abs(t) + 700 * abs(a))
    assert np.allclose(apply_similarity((fa, ft), src), dst, rtol=0, atol=1e-8)


@settings(max_examples=150, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), n=st.integers(1, similarity.SCALAR_MAX),
       noise=st.floats(0.0, 30.0))
def test_scalar_path_equals_the_numpy_path(seed, n, noise):
    src, a, t = _case(seed, n)
    rng = np.random.default_rng(seed + 1)
    z = a * (src[:, 0] + 1j * src[:, 1]) + t
    dst = np.stack([z.real, z.imag], axis=1) + noise * rng.standard_normal((n, 2))
    fast = fit_similarity(src, dst)
    fast_uv = apply_similarity(fast, src)
    with pytest.MonkeyPatch.context() as mp:
        _numpy_path(mp)
        ref = fit_similarity(src, dst)
        ref_uv = apply_similarity(ref, src)
    for x, y in zip(fast, ref):
        assert abs(x - y) <= 1e-12 * max(1.0, abs(y))
    assert np.allclose(fast_uv, ref_uv, rtol=1e-12, atol=1e-9)
    assert fast_uv.shape == ref_uv.shape == (n, 2)


@pytest.mark.parametrize('numpy_path', [False, True])
def test_degenerate_inputs(numpy_path, monkeypatch):
    if numpy_path:
        _numpy_path(monkeypatch)
    assert fit_similarity(np.empty((0, 2)), np.empty((0, 2))) == IDENTITY
    # one point, or coincident points: a pure translation
    assert fit_similarity([[1.0, 2.0]], [[4.0, 6.0]]) == (1.0 + 0.0j, 3.0 + 4.0j)
    a, t = fit_similarity([[1.0, 2.0]] * 3, [[2.0, 2.0], [4.0, 2.0], [3.0, 5.0]])
    assert a == 1.0 + 0.0j and abs(t - (2.0 + 1.0j)) < 1e-12
    # all destinations equal: |a| = 0 would collapse the points; a translation instead
    a, t = fit_similarity([[0.0, 0.0], [2.0, 0.0]], [[5.0, 5.0], [5.0, 5.0]])
    assert a == 1.0 + 0.0j and abs(t - (4.0 + 5.0j)) < 1e-12
    with pytest.raises(ValueError, match='same shape'):
        fit_similarity(np.zeros((3, 2)), np.zeros((2, 2)))
    # a lost point (NaN) stays NaN, the others move
    uv = apply_similarity((1j, 1.0 + 0j), np.array([[1.0, 0.0], [np.nan, np.nan]]))
    assert np.allclose(uv[0], [1.0, 1.0]) and np.isnan(uv[1]).all()
    assert apply_similarity(IDENTITY, np.empty((0, 2))).shape == (0, 2)
