"""
The servo step's Cholesky solves give the SVD's ``L⁺e`` or step aside.

``NormalEquations`` (``k ≥ 6`` features: ``(LᵀL)⁻¹Lᵀe``) and ``row_space_solve``
(``k < 6``, e.g. a point pair: ``Lᵀ(LLᵀ)⁻¹e``) return ``L⁺e`` and the Frobenius
condition number only when the SVD rule of ``pinv_solve`` would keep every
singular value; otherwise None, and the SVD decides.
"""

from hypothesis import given, settings, strategies as st
import numpy as np

from vs_ros.core.control.laws import (cond_from_singular_values, FAST_MAX_COND,
                                      NormalEquations, pinv_solve, row_space_solve)
from vs_ros.core.stages.control_features import FeatureSample
from vs_ros.core.stages.servo import ServoStage


def _matrix(rng, k, n, cond):
    """Return a ``k × n`` matrix with singular values spread from 1 to ``1/cond``."""
    U, _ = np.linalg.qr(rng.normal(size=(k, k)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    r = min(k, n)
    sv = np.geomspace(1.0, 1.0 / cond, r) * rng.uniform(0.5, 2.0)
    S = np.zeros((k, n))
    S[:r, :r] = np.diag(sv)
    return U @ S @ V.T


def _is_the_svd_solution(out, L, e) -> bool:
    """Check a fast solve's ``(L⁺e, κ_F)`` against ``pinv_solve``; False if it stepped aside."""
    x, _, c = pinv_solve(L, e, 1e-6, 'fro')
    if c > FAST_MAX_COND:                   # κ_F ≥ κ₂: past the bound, the SVD decides
        assert out is None
        return False
    assert out is not None
    np.testing.assert_allclose(out[0], x, rtol=0, atol=1e-9 * max(1.0, np.abs(x).max()))
    assert abs(out[1] - c) <= 1e-9 * c
    return True


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), k=st.integers(1, 5),
       cond=st.floats(1.0, 0.9 * FAST_MAX_COND))
def test_row_space_solve_is_the_svd_solution(seed, k, cond):
    rng = np.random.default_rng(seed)
    L = _matrix(rng, k, 6, cond)
    e = rng.normal(size=k)
    out = row_space_solve(L, e)
    assert pinv_solve(L, e, 1e-6, 'fro')[1] == k
    if not _is_the_svd_solution(out, L, e):
        return                              # past the bound: the SVD decides
    sv = np.linalg.svd(L, compute_uv=False)
    assert abs(out[1] - cond_from_singular_values(sv, 'fro')) <= 1e-9 * out[1]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), k=st.integers(2, 5))
def test_row_space_solve_steps_aside_when_a_row_is_redundant(seed, k):
    rng = np.random.default_rng(seed)
    L = _matrix(rng, k, 6, 10.0)
    L[-1] = 0.3 * L[0] - (0.7 * L[1] if k > 2 else 0.0)    # rank k − 1: L Lᵀ singular
    assert row_space_solve(L, rng.normal(size=k)) is None
    assert row_space_solve(_matrix(rng, k, 6, 5e6), rng.normal(size=k)) is None   # κ > 1/τ


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), k=st.integers(6, 12),
       cond=st.floats(1.0, 0.9 * FAST_MAX_COND))
def test_normal_equations_are_the_svd_solution(seed, k, cond):
    rng = np.random.default_rng(seed)
    L = _matrix(rng, k, 6, cond)
    e = rng.normal(size=k)
    W = np.empty((k, 7))
    W[:, 0], W[:, 1:] = e, L
    ne = NormalEquations(W)
    ne.gram()
    _is_the_svd_solution(ne.solve(1e-6), L, e)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), k=st.integers(1, 5),
       law=st.sampled_from(['current', 'mean', 'blend']))
def test_servo_step_with_fewer_than_six_features_matches_the_svd_step(seed, k, law):
    rng = np.random.default_rng(seed)
    labels = tuple(f'c{i}' for i in range(k))
    L_star = _matrix(rng, k, 6, 20.0)
    L = L_star + 0.05 * rng.normal(size=(k, 6))
    s_star, s = rng.normal(size=k), rng.normal(size=k)
    fast = ServoStage(law=law, lam=0.7)                 # cond_norm 'fro': the Cholesky path
    svd = ServoStage(law=law, lam=0.7)
    svd.configure(cond_norm='2')                        # κ₂ asked: always the SVD
    for st_ in (fast, svd):
        st_.set_desired(FeatureSample(labels, s_star, L_star))
    a = fast.step(FeatureSample(labels, s, L))
    b = svd.step(FeatureSample(labels, s, L))
    assert a.status is b.status and a.rank == b.rank == k
    np.testing.assert_allclose(a.twist, b.twist, rtol=0,
                               atol=1e-9 * max(1.0, np.abs(b.twist).max()))


def test_a_point_pair_step_takes_the_cholesky_path(monkeypatch):
    import vs_ros.core.stages.servo as servo_mod

    def no_svd(*_a, **_k):
        raise AssertionError('the SVD was called for a well-conditioned 4-feature step')
    rng = np.random.default_rng(3)
    labels = ('gx', 'gy', 'l', 'alpha')
    L = _matrix(rng, 4, 6, 10.0)
    stage = ServoStage(law='current', lam=0.5)
    stage.set_desired(FeatureSample(labels, np.zeros(4), L))
    monkeypatch.setattr(servo_mod, 'pinv_solve', no_svd)
    out = stage.step(FeatureSample(labels, rng.normal(size=4), L))
    assert out.rank == 4 and np.isfinite(out.twist).all() and np.abs(out.twist).max() > 0
