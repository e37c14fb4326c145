"""Learning, storing and parameterising J⊕ (paper §2.1, §3.2)."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.experiments.four_points import (camera_points, desired_pose, PixelPoints,
                                                 square_points)
from vs_ros.core.learning.jplus import (learn_from_samples, learn_pose_inverse, LearnedInverse,
                                        Parameterisation, perturbed_pose, sample_perturbations)
from vs_ros.core.learning.multiscale import learn_multiscale, MultiScaleInverse
from vs_ros.core.learning.pose_params import (params_difference, params_from_pose,
                                              pose_from_params)


def _pixel_fn():
    oP = square_points()
    feat = PixelPoints()
    return lambda cTo: feat.value(camera_points(cTo, oP))


@pytest.mark.parametrize('param', ['twist', 'pose_params'])
def test_four_point_delta_x_has_rank_8(param):
    j = learn_pose_inverse(_pixel_fn(), desired_pose(), parameterisation=param, n_samples=200)
    assert j.rank == 8                      # paper §3.3
    assert j.matrix.shape == (6, 8)
    assert j.singular_values.shape == (8,)
    assert j.n_samples + j.metadata['skipped'] == 200


def test_learn_from_samples_is_delta_theta_times_pinv_delta_x():
    rng = np.random.default_rng(3)
    dp = rng.standard_normal((40, 3))
    dx = rng.standard_normal((40, 5))
    j = learn_from_samples(dp, dx)
    np.testing.assert_allclose(j.matrix, dp.T @ np.linalg.pinv(dx.T), atol=1e-12)


def test_rank_deficient_samples_are_reported():
    rng = np.random.default_rng(4)
    dp = rng.standard_normal((30, 2))
    dx = dp @ rng.standard_normal((2, 6))   # rank 2 features
    j = learn_from_samples(dp, dx)
    assert j.rank == 2
    np.testing.assert_allclose(j.matrix @ dx.T, dp.T, atol=1e-9)


def test_save_load_roundtrip(tmp_path):
    j = learn_pose_inverse(_pixel_fn(), desired_pose(), n_samples=50,
                           feature_labels=PixelPoints().labels(4))
    path = j.save(tmp_path / 'jplus')
    k = LearnedInverse.load(path)
    np.testing.assert_array_equal(k.matrix, j.matrix)
    assert k.rank == j.rank and k.parameterisation is Parameterisation.TWIST
    assert k.feature_labels == j.feature_labels and k.param_labels[0] == 'vx'
    assert k.metadata['seed'] == 0


def test_sampling_is_seeded_and_bounded():
    a = sample_perturbations(100, [1.0, 2.0], seed=7)
    b = sample_perturbations(100, [1.0, 2.0], seed=7)
    np.testing.assert_array_equal(a, b)
    assert np.all(np.abs(a) <= [1.0, 2.0])
    with pytest.raises(ValueError):
        sample_perturbations(10, [1.0], distribution='cauchy')


def test_bad_inputs_raise():
    with pytest.raises(ValueError):
        learn_from_samples(np.zeros((3, 2)), np.zeros((4, 2)))
    with pytest.raises(ValueError):
        learn_from_samples(np.full((3, 2), np.nan), np.zeros((3, 2)))
    j = learn_from_samples(np.eye(2), np.eye(2))
    with pytest.raises(ValueError):
        j.apply(np.zeros(3))


def test_twist_perturbation_moves_camera_by_exp():
    cTs = desired_pose()
    xi = np.array([0.1, 0, 0, 0, 0, 0])
    cTo = perturbed_pose(cTs, xi, 'twist')
    # camera moved +0.1 m along its x: the object appears at x = −0.1
    np.testing.assert_allclose(cTo[:3, 3], [-0.1, 0.0, 3.0], atol=1e-12)


angles = st.floats(-3.0, 3.0)


@settings(max_examples=60, deadline=None)
@given(angles, st.floats(-1.4, 1.4), angles, st.sampled_from(['paper', 'digest']))
def test_pose_params_roundtrip(a, b, g, conv):
    theta = np.array([a, b, g, 0.1, -0.2, 3.0])
    back = params_from_pose(pose_from_params(theta, conv), conv)
    np.testing.assert_allclose(params_difference(back, theta), 0.0, atol=1e-9)


def test_paper_convention_rolls_camera_about_optical_axis():
    T = pose_from_params([0, 0, math.radians(30), 0, 0, 3])
    np.testing.assert_allclose(T[:3, 3], [0, 0, 3])
    # the camera turned +30° about the object Z: the object turns −30° in the camera frame
    np.testing.assert_allclose(T[:3, :3] @ [1, 0, 0],
                               [math.cos(-math.radians(30)), math.sin(-math.radians(30)), 0],
                               atol=1e-12)


def test_multiscale_selects_by_error_norm():
    bank = learn_multiscale(_pixel_fn(), desired_pose(), scales=(1.0, 0.1), n_samples=60)
    lo, hi = bank.error_scales
    assert lo < hi
    assert bank.select(0.5 * lo) is bank.inverses[0]
    assert bank.select(0.5 * (lo + hi)) is bank.inverses[1]
    assert bank.select(10 * hi) is bank.inverses[1]
    with pytest.raises(ValueError):
        MultiScaleInverse(bank.inverses, [1.0])
