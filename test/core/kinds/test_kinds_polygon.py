"""Planar polygon regions: rendering, L = ds/dtwist, image = geometry, lost, closed loop."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.features.base import angular_difference, FeatureError
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.features.image_moments import planar_polygon_moments
from vs_ros.core.features.planar_regions import polygon_plane, polygon_spherical_moments
from vs_ros.core.geometry import se3
from vs_ros.core.kinds import make_family, make_target
from vs_ros.core.kinds.polygon import PENTAGON, POLYGON_FAMILIES
from vs_ros.core.kinds.polygon.extraction import POLYGON_LABELS, PolygonExtractionStage
from vs_ros.core.params import ParameterError
from vs_ros.core.scenarios.runner import run_closed_loop
from vs_ros.core.scenarios.schema import load_scenario, node_schema
from vs_ros.core.sim.render import Renderer
from vs_ros.core.stages.extraction import lost_measurement, make_extraction
from vs_ros.core.vision.spherical_moments import spherical_moments

ROOT = Path(__file__).resolve().parents[3]
CAMERAS = {
    'perspective': {'model': 'perspective', 'fu': 500.0, 'width': 640, 'height': 480},
    'unified': {'model': 'unified', 'fu': 800.0, 'xi': 0.8, 'width': 640, 'height': 480},
    'fisheye': {'model': 'equidistant', 'fu': 400.0, 'width': 640, 'height': 480},
}
POLYGON = {'target.type': 'polygon', 'target.polygon': list(PENTAGON), 'target.radius': 0.1}
DESIRED = se3.pose_from_tu([0.0, 0.0, 0.5], [0.0, 0.0, 0.0])
EXTRACTOR = node_schema('feature_extractor').resolve({})
NAME = 'polygon_spherical_moments'


def _poses(rng, n):
    for _ in range(n):
        yield se3.pose_from_tu([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.4, 1.0)],
                               rng.uniform(-0.4, 0.4, 3))


def test_the_rendered_polygon_has_the_area_and_centroid_of_its_geometry():
    cam = make_camera(CAMERAS['perspective'])
    target = make_target(POLYGON)
    cTo = se3.pose_from_tu([0.03, -0.02, 0.6], [0.3, -0.2, 0.4])
    img = Renderer(cam, target.scene_object).render_float(se3.inv(cTo)) / 255.0
    vv, uu = np.mgrid[:img.shape[0], :img.shape[1]]
    m = planar_polygon_moments(target.polygon_in_camera(cTo), 1)
    k = cam.intrinsics
    area = m[(0, 0)] * k.fu * k.fv
    assert img.sum() == pytest.approx(area, rel=1e-4)
    g = np.array([(img * uu).sum(), (img * vv).sum()]) / img.sum()
    want = np.array([m[(1, 0)] * k.fu, m[(0, 1)] * k.fv]) / m[(0, 0)] + [k.u0, k.v0]
    assert np.abs(g - want).max() < 0.01          # px
    # the reflex vertex is drawn: the notch of the non-convex pentagon is background
    notch = cam.project(target.polygon_in_camera(cTo)[[2, 4]].mean(axis=0)[None])[0]
    assert img[int(round(notch[1])), int(round(notch[0]))] == 0.0


@pytest.mark.parametrize('cam_name', list(CAMERAS))
def test_the_rendered_spherical_image_has_the_moments_of_the_geometry(cam_name):
    cam = make_camera(CAMERAS[cam_name])
    target = make_target(POLYGON)
    cTo = se3.pose_from_tu([0.04, 0.02, 0.7], [0.2, -0.3, 0.5])
    img = Renderer(cam, target.scene_object).render_float(se3.inv(cTo)) / 255.0
    got = spherical_moments(img, (0, 0), cam, 2)
    want = polygon_spherical_moments(target.polygon_in_camera(cTo), 2)
    assert got[(0, 0, 0)] == pytest.approx(want[(0, 0, 0)], rel=2e-4)
    for e in ((1, 0, 0), (0, 1, 0), (0, 0, 1)):
        assert got[e] / got[(0, 0, 0)] == pytest.approx(want[e] / want[(0, 0, 0)], abs=2e-5)


def test_polygon_moments_of_a_non_convex_polygon_add_up_over_its_triangles():
    target = make_target(POLYGON)
    cP = target.polygon_in_camera(se3.pose_from_tu([0.05, -0.02, 0.6], [0.3, 0.2, 0.1]))
    whole = polygon_spherical_moments(cP, 3)
    # pentagon = triangles (0, 1, 3) + (1, 2, 3) + (0, 3, 4) (3 is the reflex vertex)
    parts = [polygon_spherical_moments(cP[list(t)], 3) for t in ((0, 1, 3), (1, 2, 3), (0, 3, 4))]
    for e, v in whole.items():
        assert v == pytest.approx(sum(p[e] for p in parts), rel=1e-9, abs=1e-15)
    assert whole[(0, 0, 0)] < polygon_spherical_moments(cP[[0, 1, 2, 4]], 0)[(0, 0, 0)]


def test_L_is_the_rate_of_s_with_the_ground_truth_plane():
    fam = make_family(NAME, make_target(POLYGON))
    fam.set_desired(DESIRED)
    diff = angular_difference(fam.feature.angular())
    for cTo in _poses(np.random.default_rng(7), 10):
        s, L = fam.compute_truth(cTo)
        num = numeric_interaction_matrix(lambda oTc: fam.from_truth(se3.inv(oTc)),
                                         se3.inv(cTo), difference=diff)
        for row, nrow in zip(L, num):           # each row at its own scale (r3 is ~1e-4)
            assert np.allclose(row, nrow, atol=1e-5 * np.abs(row).max())
        # a_s, r2, r3 are rotation invariants: zero ω block (thesis Table 2.3)
        assert np.abs(L[2:5, 3:]).max() < 1e-9 * np.abs(L[2:5, :3]).max()
        # six DOF: full rank, as a matrix of unit rows (not a scale artefact)
        Ln = L / np.linalg.norm(L, axis=1, keepdims=True)
        assert np.linalg.cond(Ln) < 1000


def test_the_plane_estimates_are_the_documented_ones():
    target = make_target(POLYGON)
    fam = make_family(NAME, target, depth_source='desired')
    s_star, L_star = fam.set_desired(DESIRED)
    assert np.allclose(fam.compute_truth(DESIRED)[1], L_star)
    fam.configure('desired', 0.8, depth_scale=2.0)
    s, L = fam.compute_truth(DESIRED)
    m = polygon_spherical_moments(target.polygon_in_camera(DESIRED))
    n_star = polygon_plane(target.polygon_in_camera(DESIRED))
    assert np.allclose(fam.feature.interaction_matrix(s, (m, n_star / 2.0)), L)
    assert not np.allclose(L, L_star)
    # constant: the fronto-parallel plane at depth.constant = the truth for such a pose
    cTo = se3.pose_from_tu([0.05, -0.03, 0.7], [0.0, 0.0, 0.4])
    flat = make_family(NAME, target, depth_source='constant', depth_constant=0.7)
    truth = make_family(NAME, target)
    assert np.allclose(flat.compute_truth(cTo)[1], truth.compute_truth(cTo)[1])
    flat.configure('constant', 1.4)
    assert not np.allclose(flat.compute_truth(cTo)[1], truth.compute_truth(cTo)[1])


def test_bad_polygons_are_refused():
    with pytest.raises(ParameterError, match='target.polygon'):
        make_target({**POLYGON, 'target.polygon': [0.0, 0.0, 0.0, 1.0, 0.0]})
    with pytest.raises(ParameterError, match='not planar'):
        make_target({**POLYGON, 'target.polygon': [0, 0, 0, .1, 0, 0, .1, .1, .05, 0, .1, 0]})
    with pytest.raises(ParameterError, match='not simple'):      # a bow tie
        make_target({**POLYGON, 'target.polygon': [0, 0, 0, .2, .1, 0, .2, 0, 0, 0, .15, 0]})
    with pytest.raises(ParameterError, match='zero area'):
        make_target({**POLYGON, 'target.polygon': [0, 0, 0, .1, 0, 0, .2, 0, 0]})
    with pytest.raises(ValueError, match='polygon target'):
        make_family(NAME, make_target({'target.type': 'sphere', 'target.radius': 0.1}))


@pytest.mark.parametrize('cam_name', list(CAMERAS))
def test_features_from_the_rendered_image_equal_the_geometry(cam_name):
    cam = make_camera(CAMERAS[cam_name])
    target = make_target(POLYGON)
    fam = make_family(NAME, target)
    fam.set_desired(DESIRED)
    cTo = se3.pose_from_tu([0.03, -0.02, 0.55], [0.2, -0.15, 0.4])
    img = Renderer(cam, target.scene_object).render(se3.inv(cTo))
    stage = make_extraction(EXTRACTOR, target, cam, DESIRED)
    assert isinstance(stage, PolygonExtractionStage)
    meas = stage.process(img)
    assert meas.valid and meas.labels == POLYGON_LABELS, stage.reason
    s_img, L_img = fam.compute(meas, cam, cTo)
    s_geo, L_geo = fam.compute_truth(cTo)
    # the feature error, in metres / radians of camera motion, is well below 1 mm / 0.1°
    dp = np.linalg.solve(L_geo, fam.feature.error(s_img, s_geo))
    assert np.linalg.norm(dp[:3]) < 1e-3 and np.linalg.norm(dp[3:]) < np.radians(0.1), dp
    assert np.allclose(L_img, L_geo, rtol=2e-2, atol=2e-2 * np.abs(L_geo).max(axis=1)[:, None])


@pytest.mark.parametrize('cam_name', ['perspective', 'unified'])
def test_a_cut_or_absent_polygon_is_reported_lost(cam_name):
    cam = make_camera(CAMERAS[cam_name])
    target = make_target(POLYGON)
    stage = make_extraction(EXTRACTOR, target, cam, DESIRED)
    render = Renderer(cam, target.scene_object)
    lost = lost_measurement(target)
    assert lost.labels == POLYGON_LABELS and not lost.valid
    fam = make_family(NAME, target)
    fam.set_desired(DESIRED)
    # cut by the right border, then behind the camera (nothing imaged)
    for t, reason in (([0.45, 0.0, 0.6], 'border'), ([0.0, 0.0, -0.6], 'no_blob')):
        cTo = se3.pose_from_tu(t, [0, 0, 0])
        meas = stage.process(render.render(se3.inv(cTo)))
        assert not meas.valid and stage.reason == reason
        assert meas.labels == lost.labels and np.isnan(meas.values).all()
        with pytest.raises(FeatureError, match='lost'):
            fam.compute(meas, cam, cTo)
    with pytest.raises(ValueError, match='lost'):
        make_extraction({**EXTRACTOR, 'sphere.truncated': 'fit'}, target, cam, DESIRED)
    # the same stage measures again once the polygon is back in view
    meas = stage.process(render.render(se3.inv(DESIRED)))
    assert meas.valid and stage.reason == 'ok'


def test_a_region_reaching_the_dead_zone_is_reported_lost():
    cam = make_camera({'model': 'paracatadioptric', 'fu': 150.0, 'width': 640, 'height': 480,
                       'dead_zone_px': 60.0})
    target = make_target(POLYGON)
    stage = PolygonExtractionStage(cam)
    render = Renderer(cam, target.scene_object)
    # the region's edge reaches into the central dead zone (deeper in, the blob has a hole)
    meas = stage.process(render.render(se3.inv(se3.pose_from_tu([0.4, 0.0, 0.5], [0, 0, 0]))))
    assert not meas.valid and stage.reason == 'dead_zone'
    meas = stage.process(render.render(se3.inv(se3.pose_from_tu([0.8, 0.0, 0.5], [0, 0, 0]))))
    assert meas.valid and stage.reason == 'ok'


@pytest.mark.parametrize('config', ['polygon_spherical.yaml', 'polygon_perspective.yaml'])
def test_polygon_config_converges_in_six_dof_from_images(config):
    params = load_scenario(ROOT / 'config' / config)
    assert params['spherical_features']['feature'] in POLYGON_FAMILIES
    assert params['controller']['dof'] == [0, 1, 2, 3, 4, 5]
    res = run_closed_loop(params, max_iterations=120, record=True)
    assert res.converged, res.summary()
    # all six DOF: the runner's pose tolerance (1 mm, 0.1°) is met, not just a small ‖e‖
    assert res.translation_error < 1e-3 and res.rotation_error < np.radians(0.1)
    assert res.error_norms[-1] < 0.01 * res.error_norms[0]
