"""Polygon image-moment family: L = ds/dtwist, image = geometry, perspective only, closed loop."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.features.base import angular_difference, FeatureError
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.features.image_moments import planar_polygon_moments, plane_parameters
from vs_ros.core.geometry import se3
from vs_ros.core.kinds import make_family, make_target, PERSPECTIVE_ONLY
from vs_ros.core.kinds.polygon import PENTAGON, POLYGON_FAMILIES
from vs_ros.core.kinds.polygon.extraction import (IMAGE_MOMENT_LABELS, metric_image_moments,
                                                  pixel_image_moments, POLYGON_LABELS,
                                                  POLYGON_MOMENT_LABELS)
from vs_ros.core.scenarios.runner import run_closed_loop
from vs_ros.core.scenarios.schema import load_scenario, node_schema
from vs_ros.core.sim.render import Renderer
from vs_ros.core.stages.extraction import make_extraction

ROOT = Path(__file__).resolve().parents[3]
PINHOLE = {'model': 'perspective', 'fu': 500.0, 'fv': 480.0, 'width': 640, 'height': 480}
POLYGON = {'target.type': 'polygon', 'target.polygon': list(PENTAGON), 'target.radius': 0.1}
DESIRED = se3.pose_from_tu([0.0, 0.0, 0.5], [0.0, 0.0, 0.0])
EXTRACTOR = node_schema('feature_extractor').resolve({})
NAME = 'polygon_image_moments'


def _poses(rng, n):
    for _ in range(n):
        yield se3.pose_from_tu([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.4, 1.0)],
                               rng.uniform(-0.4, 0.4, 3))


def test_the_family_is_registered_perspective_only_with_an_angular_alpha():
    assert NAME in POLYGON_FAMILIES and NAME in PERSPECTIVE_ONLY
    fam = make_family(NAME, make_target(POLYGON))
    assert fam.labels() == ('x_g', 'y_g', 'a_n', 'alpha', 'I_a', 'I_st')
    assert fam.feature.angular().tolist() == [False, False, False, True, False, False]
    # the spherical family of the same target kind is still built by its own class
    assert make_family('polygon_spherical_moments', make_target(POLYGON)).labels()[-1] == 'phi_z'
    with pytest.raises(FeatureError, match='set_desired'):
        fam.from_truth(DESIRED)


def test_L_is_the_rate_of_s_with_the_ground_truth_plane():
    fam = make_family(NAME, make_target(POLYGON))
    s_star, L_star = fam.set_desired(DESIRED)
    # at the fronto-parallel desired pose: a_n = Z*, L_an = [0, 0, -1, ., ., 0] (Tahri 2005)
    assert s_star[2] == pytest.approx(0.5)
    assert np.allclose(L_star[2, [0, 1, 2, 5]], [0, 0, -1, 0], atol=1e-12)
    # the two invariants: no v block when the plane is parallel to the image, no ωz
    assert np.abs(L_star[4:, [0, 1, 2, 5]]).max() < 1e-12
    diff = angular_difference(fam.feature.angular())
    for cTo in _poses(np.random.default_rng(11), 10):
        s, L = fam.compute_truth(cTo)
        num = numeric_interaction_matrix(lambda oTc: fam.from_truth(se3.inv(oTc)),
                                         se3.inv(cTo), difference=diff)
        for row, nrow in zip(L, num):           # each row at its own scale (I_a is ~1e-3)
            assert np.allclose(row, nrow, atol=1e-5 * np.abs(row).max())
        # the affine invariant's row has the form [0, 0, ., ., ., 0] (thesis 2.93)
        assert np.abs(L[4, [0, 1, 5]]).max() < 1e-9 * np.abs(L[4]).max()
        # six DOF for the (asymmetric) pentagon: full rank as a matrix of unit rows
        Ln = L / np.linalg.norm(L, axis=1, keepdims=True)
        assert np.linalg.cond(Ln) < 1000


def test_the_plane_estimates_are_the_documented_ones():
    target = make_target(POLYGON)
    fam = make_family(NAME, target, depth_source='desired')
    s_star, L_star = fam.set_desired(DESIRED)
    assert np.allclose(fam.compute_truth(DESIRED)[1], L_star)
    fam.configure('desired', 0.8, depth_scale=2.0)
    s, L = fam.compute_truth(DESIRED)
    m = planar_polygon_moments(target.polygon_in_camera(DESIRED), 3)
    n_star = plane_parameters(target.polygon_in_camera(DESIRED))
    assert np.allclose(fam.feature.interaction_matrix(s, (m, n_star / 2.0)), L)
    assert not np.allclose(L, L_star)
    cTo = se3.pose_from_tu([0.05, -0.03, 0.7], [0.0, 0.0, 0.4])
    flat = make_family(NAME, target, depth_source='constant', depth_constant=0.7)
    truth = make_family(NAME, target)
    for f in (flat, truth):
        f.set_desired(DESIRED)
    assert np.allclose(flat.compute_truth(cTo)[1], truth.compute_truth(cTo)[1])
    flat.configure('constant', 1.4)
    assert not np.allclose(flat.compute_truth(cTo)[1], truth.compute_truth(cTo)[1])


def test_pixel_moments_integrate_each_pixel_exactly_and_convert_to_metric():
    rng = np.random.default_rng(3)
    cov = rng.uniform(0, 1, (7, 9))
    M = pixel_image_moments(cov, (40, 25))
    # brute force: each pixel as a fine sub-grid of its unit square
    k = 40
    t = (np.arange(k) + 0.5) / k - 0.5
    vv, uu = np.nonzero(np.ones_like(cov))
    U = (uu[:, None, None] + 40 + t[None, :, None]) * np.ones((1, 1, k))
    V = (vv[:, None, None] + 25 + t[None, None, :]) * np.ones((1, k, 1))
    w = cov[vv, uu][:, None, None] / k ** 2
    for (i, j), val in M.items():
        assert val == pytest.approx(float((w * U ** i * V ** j).sum()), rel=1e-6)
    cam = make_camera(PINHOLE)
    m = metric_image_moments(M, cam.intrinsics)
    x, y = (U - cam.intrinsics.u0) / 500.0, (V - cam.intrinsics.v0) / 480.0
    for (i, j), val in m.items():
        want = float((w * x ** i * y ** j).sum()) / (500.0 * 480.0)
        assert val == pytest.approx(want, rel=1e-6, abs=1e-15)


@pytest.mark.parametrize('cTo', [
    se3.pose_from_tu([0.03, -0.02, 0.55], [0.2, -0.15, 0.4]),
    se3.pose_from_tu([0.06, -0.04, 0.6], [0.15, -0.1, 0.3]),
    DESIRED,
])
def test_features_from_the_rendered_image_equal_the_geometry(cTo):
    cam = make_camera(PINHOLE)
    target = make_target(POLYGON)
    fam = make_family(NAME, target)
    fam.set_desired(DESIRED)
    img = Renderer(cam, target.scene_object).render(se3.inv(cTo))
    stage = make_extraction(EXTRACTOR, target, cam, DESIRED)
    meas = stage.process(img)
    assert meas.valid and meas.labels == POLYGON_LABELS, stage.reason
    assert POLYGON_LABELS == POLYGON_MOMENT_LABELS + IMAGE_MOMENT_LABELS
    s_img, L_img = fam.compute(meas, cam, cTo)
    s_geo, L_geo = fam.compute_truth(cTo)
    # the feature error, in metres / radians of camera motion: ~1 mm / 0.1°
    dp = np.linalg.solve(L_geo, fam.feature.error(s_img, s_geo))
    assert np.linalg.norm(dp[:3]) < 1.5e-3 and np.linalg.norm(dp[3:]) < np.radians(0.15), dp
    assert np.abs(s_img[:4] - s_geo[:4]).max() < 2e-4
    assert np.allclose(L_img, L_geo, rtol=2e-2, atol=2e-2 * np.abs(L_geo).max(axis=1)[:, None])


def test_a_non_perspective_camera_and_a_lost_region_are_refused():
    target = make_target(POLYGON)
    fam = make_family(NAME, target)
    fam.set_desired(DESIRED)
    cam = make_camera({'model': 'unified', 'fu': 800.0, 'xi': 0.8, 'width': 640, 'height': 480})
    meas = make_extraction(EXTRACTOR, target, cam, DESIRED).process(
        Renderer(cam, target.scene_object).render(se3.inv(DESIRED)))
    with pytest.raises(FeatureError, match='perspective'):
        fam.compute(meas, cam, DESIRED)
    cam = make_camera(PINHOLE)
    stage = make_extraction(EXTRACTOR, target, cam, DESIRED)
    meas = stage.process(Renderer(cam, target.scene_object).render(
        se3.inv(se3.pose_from_tu([0.45, 0.0, 0.6], [0, 0, 0]))))
    assert not meas.valid and stage.reason == 'border'
    with pytest.raises(FeatureError, match='lost'):
        fam.compute(meas, cam, DESIRED)


def test_the_image_moment_config_converges_in_six_dof_from_images():
    params = load_scenario(ROOT / 'config' / 'polygon_image_moments.yaml')
    assert params['spherical_features']['feature'] == NAME
    assert params['controller']['dof'] == [0, 1, 2, 3, 4, 5]
    res = run_closed_loop(params, max_iterations=120, record=True)
    assert res.converged, res.summary()
    # all six DOF: the runner's pose tolerance (1 mm, 0.1°) is met, not just a small ‖e‖
    assert res.translation_error < 1e-3 and res.rotation_error < np.radians(0.1)
    assert res.error_norms[-1] < 0.01 * res.error_norms[0]
