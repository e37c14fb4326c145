"""Point feature s1 = (x, y) (thesis 2.1) against the simulator: FD of L, image vs geometry."""

import numpy as np
import pytest

from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.features.points import PointsXY
from vs_ros.core.geometry import se3
from vs_ros.core.sim.render import Renderer
from vs_ros.core.sim.scene import PointSet
from vs_ros.core.vision.dots import detect_dots
from vs_ros.core.vision.tracking import DotTracker


def _random_pose(rng):
    """Return a camera pose looking at the square from 1.5–4 m, tilted and rolled."""
    tu = rng.uniform(-0.4, 0.4, 3)
    tu[2] = rng.uniform(-np.pi, np.pi)
    cTo = se3.pose_from_tu([rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
                            rng.uniform(1.5, 4.0)], tu)
    return se3.inv(cTo)


@pytest.mark.parametrize('seed', range(60))
def test_interaction_matrix_matches_finite_differences_of_the_simulation(seed):
    rng = np.random.default_rng(seed)
    target = PointSet.square(1.0)
    oTc = _random_pose(rng)
    feat = PointsXY(len(target))

    def s_of(T):
        return feat.from_geometry(target.points_in_camera(T))
    P = target.points_in_camera(oTc)
    L = feat.interaction_matrix(s_of(oTc), P[:, 2])
    L_num = numeric_interaction_matrix(s_of, oTc, h=1e-6)
    assert np.allclose(L, L_num, rtol=1e-6, atol=1e-8)
    # a sign error in any of the six columns would be caught
    for j in range(6):
        assert np.allclose(L[:, j], L_num[:, j], atol=1e-7)


def test_features_from_the_rendered_image_equal_features_from_geometry():
    cam = PerspectiveCamera.from_focal(500.0, 640, 480)
    target = PointSet.square(1.0)
    rng = np.random.default_rng(7)
    oTc = _random_pose(rng)
    while not cam.visible(target.points_in_camera(oTc), margin=8).all():
        oTc = _random_pose(rng)
    img = Renderer(cam, target, dot_radius_px=4.0).render(oTc)
    truth_uv = cam.project(target.points_in_camera(oTc))
    tracker = DotTracker(4, initial='nearest', reference_uv=truth_uv)
    res = tracker.update(detect_dots(img))
    assert res.valid.all()
    feat = PointsXY(4)
    s_img = feat.from_image(cam.pixel_to_metric(res.uv))
    s_geo = feat.from_geometry(target.points_in_camera(oTc))
    assert np.abs(s_img - s_geo).max() * 500.0 < 0.05     # < 0.05 px


def test_bad_inputs_raise():
    feat = PointsXY(2)
    from vs_ros.core.features.base import FeatureError
    with pytest.raises(FeatureError):
        feat.from_geometry(np.array([[0, 0, -1.0], [0, 0, 1.0]]))
    with pytest.raises(FeatureError):
        feat.interaction_matrix(np.zeros(4), [1.0, 0.0])
    with pytest.raises(FeatureError):
        feat.from_image(np.full((2, 2), np.nan))
