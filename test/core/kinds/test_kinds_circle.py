"""3D-circle families: L = d s / d twist, image path = geometry, lost regions, closed loop."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.features.base import angular_difference, FeatureError
from vs_ros.core.features.circles import circle_plane
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.geometry import se3
from vs_ros.core.kinds import make_family, make_target
from vs_ros.core.kinds.circle import CIRCLE_FAMILIES
from vs_ros.core.kinds.circle.extraction import CircleExtractionStage, REGION_LABELS
from vs_ros.core.params import ParameterError
from vs_ros.core.scenarios.runner import run_closed_loop
from vs_ros.core.scenarios.schema import load_scenario, node_schema
from vs_ros.core.sim.render import Renderer
from vs_ros.core.stages.extraction import lost_measurement, make_extraction
from vs_ros.core.stages.simulation import pose_param
from vs_ros.core.vision.blobs import extract_region, region_moments

ROOT = Path(__file__).resolve().parents[3]
CAMERAS = {
    'perspective': {'model': 'perspective', 'fu': 500.0, 'width': 640, 'height': 480},
    'unified': {'model': 'unified', 'fu': 300.0, 'xi': 0.8, 'width': 640, 'height': 480},
    'paracatadioptric': {'model': 'paracatadioptric', 'fu': 200.0, 'width': 640,
                         'height': 480},
    'fisheye': {'model': 'equidistant', 'fu': 200.0, 'width': 640, 'height': 480},
}
CIRCLE = {'target.type': 'circle', 'target.radius': 0.1, 'target.center': [0.02, 0.01, 0.0],
          'target.normal': [0.0, 0.1, 1.0], 'target.width': 0.0}
DESIRED = se3.pose_from_tu([0.05, 0.03, 0.8], [0.3, -0.2, 0.0])
EXTRACTOR = node_schema('feature_extractor').resolve({})


def _poses(rng, n):
    for _ in range(n):
        yield se3.pose_from_tu([*rng.uniform(-0.15, 0.15, 2), rng.uniform(0.6, 1.4)],
                               rng.uniform(-0.5, 0.5, 3))


@pytest.mark.parametrize('name', CIRCLE_FAMILIES)
def test_circle_families_L_is_the_rate_of_s_with_ground_truth_plane(name):
    fam = make_family(name, make_target(CIRCLE))
    fam.set_desired(DESIRED)
    diff = angular_difference(fam.feature.angular())
    for cTo in _poses(np.random.default_rng(4), 12):
        s, L = fam.compute_truth(cTo)
        num = numeric_interaction_matrix(lambda oTc: fam.from_truth(se3.inv(oTc)),
                                         se3.inv(cTo), difference=diff)
        scale = max(1.0, np.abs(L).max())
        assert np.allclose(L, num, atol=2e-6 * scale), name
        # the rotation about the circle's own axis leaves s unchanged: L has that null twist
        c = fam.target.circle_in_camera(cTo)
        null = np.concatenate([np.cross(c.centre, c.normal), c.normal])
        assert np.abs(L @ null).max() < 1e-6 * scale


@pytest.mark.parametrize('name', CIRCLE_FAMILIES)
def test_circle_plane_estimates_are_the_documented_ones(name):
    fam = make_family(name, make_target(CIRCLE), depth_source='desired')
    s_star, L_star = fam.set_desired(DESIRED)
    # desired: L at the desired pose is L*; depth.scale k divides the plane n* by k
    assert np.allclose(fam.compute_truth(DESIRED)[1], L_star)
    n_star = circle_plane(fam.target.circle_in_camera(DESIRED))
    fam.configure('desired', 0.8, depth_scale=2.0)
    s, L = fam.compute_truth(DESIRED)
    assert np.allclose(fam._L(s, fam._truth(DESIRED)[1], n_star / 2.0), L)
    assert not np.allclose(L, L_star)
    # constant: the fronto-parallel plane at depth.constant = the truth for such a circle
    flat = make_family(name, make_target({**CIRCLE, 'target.center': [0.0, 0.0, 0.0],
                                          'target.normal': [0.0, 0.0, 1.0]}),
                       depth_source='constant', depth_constant=0.7)
    flat.set_desired(DESIRED)
    cTo = se3.pose_from_tu([0.08, -0.05, 0.7], [0.0, 0.0, 0.4])
    truth = make_family(name, flat.target)
    truth.set_desired(DESIRED)
    if name == 'circle_spherical_moments_yz':
        cTo = se3.pose_from_tu([0.2, -0.1, 0.7], [0.0, 0.0, 0.4])   # φz needs anisotropy
    assert np.allclose(flat.compute_truth(cTo)[1], truth.compute_truth(cTo)[1])
    flat.configure('constant', 1.4)
    assert not np.allclose(flat.compute_truth(cTo)[1], truth.compute_truth(cTo)[1])


def test_circle_ellipse_moments_need_a_perspective_camera():
    fam = make_family('circle_ellipse_moments', make_target(CIRCLE))
    with pytest.raises(FeatureError, match='perspective'):
        fam.check_camera(make_camera(CAMERAS['unified']))
    with pytest.raises(ValueError, match='circle target'):
        make_family('circle_spherical_moments', make_target({**CIRCLE, 'target.type': 'sphere'}))


def test_bad_circle_parameters_are_refused():
    with pytest.raises(ParameterError, match='target.width'):
        make_target({**CIRCLE, 'target.width': 0.1})
    with pytest.raises(ParameterError, match='target.normal'):
        make_target({**CIRCLE, 'target.normal': [0.0, 0.0, 0.0]})


def test_a_ring_is_measured_as_the_disc_its_outer_edge_bounds():
    cam = make_camera(CAMERAS['perspective'])
    cTo = se3.pose_from_tu([0.05, -0.03, 0.8], [0.3, -0.2, 0.4])
    out = []
    for w in (0.0, 0.02):
        target = make_target({**CIRCLE, 'target.width': w})
        img = Renderer(cam, target.scene_object).render(se3.inv(cTo))
        region = extract_region(img, hollow=True, min_area=1)
        out.append(np.array(region_moments(region.coverage, region.origin)))
        if w:
            # a ring, not a disc, was drawn: without `hollow` its level is the hole's (the
            # median of the filled interior), so there is no contrast and no region
            assert (img > 128).sum() < 0.5 * out[0][0]
            assert extract_region(img, min_area=1) is None
    assert np.allclose(out[0], out[1], rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize('width', [0.0, 0.02])
@pytest.mark.parametrize('cam_name', list(CAMERAS))
@pytest.mark.parametrize('name', CIRCLE_FAMILIES)
def test_circle_features_from_the_rendered_image_equal_the_geometry(name, cam_name, width):
    cam = make_camera(CAMERAS[cam_name])
    target = make_target({**CIRCLE, 'target.width': width})
    fam = make_family(name, target)
    if name == 'circle_ellipse_moments' and cam_name != 'perspective':
        with pytest.raises(FeatureError):
            fam.check_camera(cam)
        return
    fam.set_desired(DESIRED)
    cTo = se3.pose_from_tu([0.06, -0.04, 0.7], [0.3, -0.2, 0.4])
    img = Renderer(cam, target.scene_object).render(se3.inv(cTo))
    stage = make_extraction(EXTRACTOR, target, cam, DESIRED)
    assert isinstance(stage, CircleExtractionStage)
    meas = stage.process(img)
    assert meas.valid and meas.labels == REGION_LABELS, stage.reason
    s_img, L_img = fam.compute(meas, cam, cTo)
    s_geo, L_geo = fam.compute_truth(cTo)
    if name == 'circle_ellipse_moments':
        err = np.abs(s_img - s_geo) / np.abs(s_geo).max()
        assert err.max() < 2e-4, err
    else:
        assert np.abs(s_img[:3] - s_geo[:3]).max() / np.linalg.norm(s_geo[:3]) < 2e-3
        assert np.abs(s_img[3:] - s_geo[3:]).max() < 1e-2     # rad
    assert np.allclose(L_img, L_geo, rtol=2e-2, atol=2e-2 * np.abs(L_geo).max())


@pytest.mark.parametrize('cam_name', ['perspective', 'unified'])
def test_a_cut_or_absent_circle_is_reported_lost(cam_name):
    cam = make_camera(CAMERAS[cam_name])
    target = make_target({**CIRCLE, 'target.width': 0.02})
    stage = make_extraction(EXTRACTOR, target, cam, DESIRED)
    render = Renderer(cam, target.scene_object)
    lost = lost_measurement(target)
    assert lost.labels == REGION_LABELS and not lost.valid
    # cut by the right (bottom) border, then behind the camera (nothing imaged)
    cut = [0.5, 0.0, 0.8] if cam_name == 'perspective' else [0.0, 1.2, 0.5]
    for t, reason in ((cut, 'border'), ([0.0, 0.0, -0.8], 'no_blob')):
        cTo = se3.pose_from_tu(t, [0, 0, 0])
        meas = stage.process(render.render(se3.inv(cTo)))
        assert not meas.valid and stage.reason == reason
        assert meas.labels == lost.labels
        for name in CIRCLE_FAMILIES[1:]:
            fam = make_family(name, target)
            fam.set_desired(DESIRED)
            with pytest.raises(FeatureError, match='lost'):
                fam.compute(meas, cam, cTo)
    # the same stage measures again once the circle is back in view
    meas = stage.process(render.render(se3.inv(DESIRED)))
    assert meas.valid and stage.reason == 'ok'


def test_the_circle_extractor_refuses_the_fit_policy():
    target = make_target(CIRCLE)
    with pytest.raises(ValueError, match='lost'):
        make_extraction({**EXTRACTOR, 'sphere.truncated': 'fit'}, target,
                        make_camera(CAMERAS['perspective']), DESIRED)


@pytest.mark.parametrize('config', ['circle_perspective.yaml', 'circle_spherical.yaml'])
def test_circle_config_converges_in_closed_loop_from_images(config):
    params = load_scenario(ROOT / 'config' / config)
    res = run_closed_loop(params, max_iterations=200, record=True)
    assert res.converged, res.summary()
    assert res.error_norms[-1] < 0.01 * res.error_norms[0]
    # five DOF: the camera ends anywhere on the rotation about the circle's axis, with the
    # circle where the desired pose sees it (centre < 1 mm, normal < 0.1°)
    target = make_target(params['sim_robot'])
    want = target.circle_in_camera(pose_param(params['sim_robot']['desired_pose']))
    got = target.circle_in_camera(se3.inv(res.poses[-1]))
    assert np.linalg.norm(got.centre - want.centre) < 1e-3
    assert np.degrees(np.arccos(np.clip(got.normal @ want.normal, -1, 1))) < 0.1
    assert params['controller']['dof'] == [0, 1, 2, 3, 4]
