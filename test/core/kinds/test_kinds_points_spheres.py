"""Pipeline feature families: image path = geometry path, and L = d s / d twist (wiring check)."""

import numpy as np
import pytest

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.features.base import FeatureError
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.geometry import se3
from vs_ros.core.kinds import make_family, make_target
from vs_ros.core.kinds.marked_sphere import MARKED_FAMILIES
from vs_ros.core.kinds.marked_sphere.extraction import MarkedSphereExtractionStage
from vs_ros.core.kinds.points import POINT_FAMILIES
from vs_ros.core.kinds.points.extraction import ExtractionStage
from vs_ros.core.kinds.sphere.extraction import SphereExtractionStage
from vs_ros.core.sim.render import Renderer
from vs_ros.core.vision.measurement import Measurement

CAMERAS = {
    'perspective': {'model': 'perspective', 'fu': 500.0, 'width': 640, 'height': 480},
    'unified': {'model': 'unified', 'fu': 300.0, 'xi': 0.8, 'width': 640, 'height': 480},
    'paracatadioptric': {'model': 'paracatadioptric', 'fu': 200.0, 'width': 640,
                         'height': 480},
    'fisheye': {'model': 'equidistant', 'fu': 200.0, 'width': 640, 'height': 480},
}
TARGET = {'target.type': 'square', 'target.side': 1.0, 'target.radius': 0.1,
          'target.mark_distance': 0.0, 'target.mark_angle': np.pi / 4}


def _pose(rng, depth=(2.0, 3.5), roll=np.pi, tilt=0.3):
    tu = rng.uniform(-tilt, tilt, 3)
    tu[2] = rng.uniform(-roll, roll)
    return se3.pose_from_tu([*rng.uniform(-0.2, 0.2, 2), rng.uniform(*depth)], tu)


def _wrap_diff(family):
    mask = family.feature.angular()

    def diff(a, b):
        d = a - b
        d[mask] = np.mod(d[mask] + np.pi, 2 * np.pi) - np.pi
        return d
    return diff


@pytest.mark.parametrize('name', [f for f in POINT_FAMILIES if not f.startswith('point_pair')])
def test_point_families_L_is_the_rate_of_s_with_ground_truth_estimates(name):
    target = make_target(TARGET)
    fam = make_family(name, target, depth_source='ground_truth')
    rng = np.random.default_rng(1)
    fam.set_desired(se3.pose_from_tu([0, 0, 3.0], [0, 0, 0]))
    for _ in range(20):
        cTo = _pose(rng, roll=2.5)
        s, L = fam.compute_truth(cTo)
        num = numeric_interaction_matrix(lambda oTc: fam.from_truth(se3.inv(oTc)),
                                         se3.inv(cTo), difference=_wrap_diff(fam))
        assert np.allclose(L, num, rtol=1e-5, atol=1e-6), name


@pytest.mark.parametrize('name', ['sphere_centre', 'sphere_cylindrical', 'sphere_s1'])
def test_sphere_families_L_is_the_rate_of_s(name):
    target = make_target({**TARGET, 'target.type': 'sphere'})
    fam = make_family(name, target)
    fam.set_desired(se3.pose_from_tu([0.1, 0.05, 1.0], [0, 0, 0]))
    rng = np.random.default_rng(2)
    for _ in range(20):
        cTo = _pose(rng, depth=(0.6, 1.5))
        s, L = fam.compute_truth(cTo)
        num = numeric_interaction_matrix(lambda oTc: fam.from_truth(se3.inv(oTc)),
                                         se3.inv(cTo), difference=_wrap_diff(fam))
        assert np.allclose(L, num, rtol=1e-5, atol=1e-6), name


@pytest.mark.parametrize('name', MARKED_FAMILIES)
def test_marked_families_L_is_the_rate_of_s(name):
    target = make_target({**TARGET, 'target.type': 'cc_sphere'})
    fam = make_family(name, target)
    fam.set_desired(se3.pose_from_tu([0.0, 0.0, 0.8], [0.3, 0, 0]))
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(40):
        cTo = se3.pose_from_tu([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.6, 1.2)],
                               [0.3 + rng.uniform(-0.2, 0.2), *rng.uniform(-0.2, 0.2, 2)])
        try:
            s, L = fam.compute_truth(cTo)
        except FeatureError:
            continue
        num = numeric_interaction_matrix(lambda oTc: fam.from_truth(se3.inv(oTc)),
                                         se3.inv(cTo), h=1e-7)
        scale = max(1.0, np.abs(L).max())
        if name == 'marked_sphere_cowan':
            # (3.11)'s ζ rows are exact at ζ = 0 only (digest §8.1): compare the rest
            assert np.allclose(L[:4], num[:4], atol=1e-5 * scale)
        else:
            assert np.allclose(L, num, atol=1e-5 * scale), name
        checked += 1
    assert checked >= 20


def test_marked_sphere_frames_of_simulator_and_feature_library_agree():
    for kind in ('cc_sphere', 'special_sphere'):
        target = make_target({**TARGET, 'target.type': kind})
        cTo = se3.pose_from_tu([0.05, -0.02, 0.9], [0.4, -0.2, 1.0])
        truth = target.scene_object.in_camera(se3.inv(cTo))
        view = target.view(cTo)
        assert np.allclose(truth['cP'][0], view.p1) and np.allclose(truth['cP'][1], view.p2)
        assert np.allclose(truth['cO'], view.centre)


@pytest.mark.parametrize('cam_name', list(CAMERAS))
@pytest.mark.parametrize('name', ['point_sphere', 'point_spherical', 'point_xy',
                                  'point_cloud', 'point_catadioptric'])
def test_point_features_from_the_rendered_image_equal_the_geometry(cam_name, name):
    cam = make_camera(CAMERAS[cam_name])
    target = make_target(TARGET)
    try:
        fam = make_family(name, target, xi=cam.xi or 0.0)
        fam.check_camera(cam)
    except (FeatureError, ValueError):
        if name in ('point_xy',) or (name == 'point_catadioptric' and cam_name == 'fisheye'):
            return   # perspective-only families refuse other cameras, as they must
        raise
    if name == 'point_catadioptric' and cam_name == 'fisheye':
        return
    cTo_star = se3.pose_from_tu([0, 0, 3.0], [0, 0, 0])
    fam.set_desired(cTo_star)
    cTo = se3.pose_from_tu([0.1, -0.05, 2.5], [0.1, -0.1, 0.6])
    oTc = se3.inv(cTo)
    img = Renderer(cam, target.scene_object, dot_radius_px=3.0).render(oTc)
    ref = cam.project(target.camera_points(cTo_star))
    ext = ExtractionStage(target.n_points, ref, 'rigid')
    meas = ext.process(img)
    s_img, L_img = fam.compute(meas, cam, cTo)
    s_geo, L_geo = fam.compute_truth(cTo)
    # angles of rays near the optical axis amplify the ~0.01 px centroid error
    tol = 1e-3 if name == 'point_spherical' else 2e-4
    assert np.abs(s_img - s_geo).max() < tol, (cam_name, name)
    assert np.allclose(L_img, L_geo, rtol=2e-2, atol=2e-3)


@pytest.mark.parametrize('cam_name', ['perspective', 'unified', 'paracatadioptric'])
def test_sphere_centre_from_the_rendered_image_equals_the_geometry(cam_name):
    cam = make_camera(CAMERAS[cam_name])
    target = make_target({**TARGET, 'target.type': 'sphere', 'target.radius': 0.1})
    fam = make_family('sphere_centre', target)
    cTo = se3.pose_from_tu([0.08, -0.04, 0.7], [0.0, 0.0, 0.0])
    img = Renderer(cam, target.scene_object).render(se3.inv(cTo))
    meas = SphereExtractionStage().process(img)
    s_img, _ = fam.compute(meas, cam, cTo)
    assert np.abs(s_img - fam.from_truth(cTo)).max() / np.linalg.norm(s_img) < 2e-3


def test_marked_sphere_features_from_the_rendered_image_equal_the_geometry():
    cam = make_camera(CAMERAS['perspective'])
    target = make_target({**TARGET, 'target.type': 'cc_sphere', 'target.radius': 0.1})
    cTo_star = se3.pose_from_tu([0.0, 0.0, 0.6], [0.2, 0.0, 0.0])
    fam = make_family('marked_sphere_sn', target)
    fam.set_desired(cTo_star)
    ref = cam.project(target.camera_points(cTo_star))
    stage = MarkedSphereExtractionStage(ref)
    cTo = se3.pose_from_tu([0.03, -0.02, 0.65], [0.15, 0.05, 0.1])
    meas = stage.process(Renderer(cam, target.scene_object).render(se3.inv(cTo)))
    s_img, _ = fam.compute(meas, cam, cTo)
    s_geo = fam.from_truth(cTo)
    assert np.abs(s_img - s_geo).max() < 2e-2


def test_lost_measurements_raise_feature_errors():
    target = make_target(TARGET)
    fam = make_family('point_spherical', target)
    cam = make_camera(CAMERAS['perspective'])
    lost = Measurement.from_points(np.full((4, 2), np.nan), np.zeros(4, bool))
    with pytest.raises(FeatureError, match='lost'):
        fam.compute(lost, cam, None)
    with pytest.raises(ValueError, match='needs a sphere target'):
        make_family('sphere_centre', target)
    with pytest.raises(ValueError, match='unknown feature family'):
        make_family('magic', target)


@pytest.mark.parametrize('name', ['point_pair_segment', 'point_pair_normalised',
                                  'point_pair_distance_orientation'])
def test_point_pair_families_L_is_the_rate_of_s(name):
    target = make_target({**TARGET, 'target.type': 'points',
                          'target.points': [-0.3, 0.1, 0.0, 0.35, -0.05, 0.1]})
    fam = make_family(name, target)
    fam.set_desired(se3.pose_from_tu([0, 0, 2.0], [0, 0, 0]))
    rng = np.random.default_rng(4)
    for _ in range(20):
        cTo = _pose(rng, roll=2.5)
        s, L = fam.compute_truth(cTo)
        num = numeric_interaction_matrix(lambda oTc: fam.from_truth(se3.inv(oTc)),
                                         se3.inv(cTo), difference=_wrap_diff(fam))
        assert np.allclose(L, num, rtol=1e-5, atol=1e-6), name
