"""Tag pose families (PBVS, 2.5D): PnP through every model, L vs finite differences, loops."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.features.base import FeatureError
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.geometry import se3
from vs_ros.core.kinds import make_target
from vs_ros.core.kinds.tags.pose_families import pose_from_corners, TAG_POSE_FAMILIES
from vs_ros.core.loop.scenario import run
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.control_features import ControlFeatureStage
from vs_ros.core.vision.measurement import Measurement

from pathlib import Path  # noqa: I100

ROOT = Path(__file__).resolve().parents[3]
TAG = {'target.type': 'tag', 'target.tag_dictionary': 'apriltag_36h11', 'target.tag_id': 0,
       'target.tag_side': 0.25, 'target.tag_margin': 1}
DESIRED = se3.pose_from_tu([0.0, 0.0, 1.0], [0, 0, 0])
CAMERAS = {
    'perspective': {'model': 'perspective', 'fu': 800.0, 'width': 640, 'height': 480},
    'unified': {'model': 'unified', 'fu': 400.0, 'xi': 0.8, 'width': 640, 'height': 480},
    'fisheye': {'model': 'equidistant', 'fu': 250.0, 'width': 640, 'height': 480},
}
poses = st.tuples(st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(0.6, 2.5),
                  st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(-3.1, 3.1))


@pytest.mark.parametrize('cam_name', tuple(CAMERAS))
@settings(max_examples=30, deadline=None)
@given(p=poses)
def test_pnp_recovers_the_pose_through_every_model(cam_name, p):
    cam = make_camera(CAMERAS[cam_name])
    Po = make_target(TAG).points_o
    cTo = se3.pose_from_tu(p[:3], p[3:])
    P = Po @ cTo[:3, :3].T + cTo[:3, 3]
    T = pose_from_corners(Po, cam.lift(cam.project(P)))
    dt, dr = se3.pose_error(T, cTo)
    # exact corners; the refinement (solvePnPRefineLM) stops on a step below 1e-12, and near a
    # fronto-parallel view the pose is ill-conditioned (a tilt about an in-plane axis trades
    # against a shift: cond ~1e3-1e5), so the error reaches ~2e-9 there (hypothesis found
    # 1.7e-9 m at a 6e-8 rad tilt, on Python 3.12). 1e-7 keeps five orders below any real
    # error (a flipped corner or sign is > 1e-2 off).
    assert dt < 1e-7 * max(1.0, p[2]) and dr < 1e-7


def test_an_exactly_fronto_parallel_view_has_a_pose():
    """IPPE fails there (measured); the fallbacks find it."""
    Po = make_target(TAG).points_o
    for roll in (0.0, 0.01, np.pi / 2):
        cTo = se3.pose_from_tu([0.0, 0.0, 1.0], [0.0, 0.0, roll])
        P = Po @ cTo[:3, :3].T + cTo[:3, 3]
        T = pose_from_corners(Po, P / np.linalg.norm(P, axis=1, keepdims=True))
        assert max(se3.pose_error(T, cTo)) < 1e-9


@pytest.mark.parametrize('name', TAG_POSE_FAMILIES)
def test_L_is_the_rate_of_s_and_the_image_path_matches(name):
    target = make_target(TAG)
    cam = make_camera(CAMERAS['perspective'])
    stage = ControlFeatureStage(name, target)
    s_star = stage.desired(DESIRED)
    assert np.allclose(s_star.s[3:], 0) and len(stage.labels()) == 6
    rng = np.random.default_rng(3)
    for _ in range(10):
        cTo = se3.pose_from_tu([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.7, 1.8)],
                               rng.uniform(-0.4, 0.4, 3))
        oTc = se3.inv(cTo)
        got = stage.compute_truth(oTc)
        N = numeric_interaction_matrix(lambda T: stage.compute_truth(T).s, oTc)
        np.testing.assert_allclose(got.L, N, atol=1e-6 * max(1.0, np.abs(N).max()))
        P = target.camera_points(cTo)
        meas = Measurement.from_points(cam.project(P), np.ones(4, bool))
        img = stage.compute(meas, cam, None)        # no pose: the families never read it
        np.testing.assert_allclose(img.s, got.s, atol=1e-9)
        np.testing.assert_allclose(img.L, got.L, atol=1e-9)
    assert not stage.uses_pose()


def test_a_lost_corner_is_a_feature_error():
    stage = ControlFeatureStage('pbvs', make_target(TAG))
    stage.desired(DESIRED)
    cam = make_camera(CAMERAS['perspective'])
    uv = cam.project(make_target(TAG).camera_points(DESIRED))
    valid = np.array([True, True, True, False])
    with pytest.raises(FeatureError):
        stage.compute(Measurement.from_points(uv, valid), cam)


def test_pbvs_tag_config_converges_on_a_straight_line():
    """config/pbvs_tag.yaml: ViSP's servoSimu3D start; the camera centre's path ≤ 1.02 chord."""
    res = run(load_scenario(ROOT / 'config' / 'pbvs_tag.yaml'), max_iterations=400)
    assert res.converged, res.summary()
    assert res.path_length <= 1.02 * res.chord, (res.path_length, res.chord)
