"""The paper's illustrative examples of J⊕ (Lapresté et al. §2.3)."""

import numpy as np
import pytest

from vs_ros.core.learning.jplus import learn_from_samples, learn_inverse


def _quadratic(a):
    def f(t):
        t1, t2 = t
        return a @ np.array([t1, t2, t1 * t2, t1 ** 2, t2 ** 2])
    return f


def _out_of_sample_errors(n_pert, seed=0, p=7):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((p, 5))
    f = _quadratic(a)
    d_theta = rng.uniform(-1, 1, (n_pert, 2))
    jplus = learn_inverse(f, np.zeros(2), d_theta)
    fresh = rng.uniform(-1, 1, (50, 2))
    dx = np.array([f(t) for t in fresh])
    jac_pinv = np.linalg.pinv(a[:, :2])          # J_f(0) = (a_i1, a_i2)
    err_oplus = np.linalg.norm(dx @ jplus.matrix.T - fresh)
    err_pinv = np.linalg.norm(dx @ jac_pinv.T - fresh)
    return err_oplus, err_pinv, jplus.rank


@pytest.mark.parametrize('n_pert', [5, 6, 10, 50, 500])
def test_quadratic_jplus_exact_out_of_sample_from_five_perturbations(n_pert):
    err_oplus, err_pinv, rank = _out_of_sample_errors(n_pert)
    assert err_oplus < 1e-10          # the paper's ~1e-14 pattern
    assert err_pinv > 1e-2            # J_f⁺ stays a local approximation
    assert rank == 5


@pytest.mark.parametrize('n_pert', [1, 2, 3, 4])
def test_quadratic_jplus_not_exact_with_fewer_than_five(n_pert):
    err_oplus, _, rank = _out_of_sample_errors(n_pert)
    assert err_oplus > 1e-3
    assert rank == n_pert


def _rosenbrock(P):
    u, v = P[..., 0], P[..., 1]
    return (u - 1.0) ** 2 + 10.0 * (u ** 2 - v) ** 2


def _rosenbrock_step(p, q, start, seed=0, shift=(0.5, 0.0)):
    """Digest §5.2 reading: probes P_e^i near (1, 1), perturbations Δr_j, one J⊕ step."""
    rng = np.random.default_rng(seed)
    probes = np.array([1.0, 1.0]) + rng.uniform(-0.5, 0.5, (p, 2))
    d_r = rng.uniform(-0.5, 0.5, (q, 2))
    # Δx_ij = r(P_e^i + Δr_j) − r(P_e^i): one sample (row) per perturbation j
    dx = _rosenbrock(probes[None, :, :] + d_r[:, None, :]) - _rosenbrock(probes)[None, :]
    jplus = learn_from_samples(d_r, dx)

    def r0(P):
        return _rosenbrock(P - np.asarray(shift))

    theta0 = np.asarray(start, dtype=float)
    x = r0(theta0 + probes - 1.0)
    x_c = _rosenbrock(probes)
    return theta0 - jplus.apply(x - x_c), jplus.rank


@pytest.mark.parametrize('start', [(0.0, 0.0), (-1.0, 2.0), (2.5, -0.5)])
def test_rosenbrock_minimum_in_one_iteration_with_p_q_5(start):
    theta1, rank = _rosenbrock_step(5, 5, start)
    assert rank == 5
    np.testing.assert_allclose(theta1, [1.5, 1.0], atol=1e-8)


@pytest.mark.parametrize('p, q', [(4, 5), (5, 4)])
def test_rosenbrock_not_one_iteration_with_4(p, q):
    theta1, _ = _rosenbrock_step(p, q, (0.0, 0.0))
    assert np.linalg.norm(theta1 - [1.5, 1.0]) > 1e-3
