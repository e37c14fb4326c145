"""Real-robot pieces without DDS: teach files, on-robot J⊕, compressed input, undistortion."""

from pathlib import Path

import cv2
import numpy as np
import pytest

from vs_ros.core.cameras.camera_info import (from_camera_info_fields, pinhole_distortion,
                                             undistort_pixels, UnsupportedDistortion)
from vs_ros.core.geometry.se3 import exp_se3, inv, log_se3, pose_from_tu
from vs_ros.core.kinds import make_family
from vs_ros.core.kinds import make_target
from vs_ros.core.learning.on_robot import (CommandedOdometry, conditioning, integrate_command,
                                           LearnConfig, LearnState, OnRobotLearner,
                                           twist_to_frame)
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.control_features import FeatureSample
from vs_ros.core.stages.extraction import make_extraction
from vs_ros.core.stages.learned import learn_for_scenario
from vs_ros.core.stages.simulation import pose_param, SimulationStage
from vs_ros.core.stages.teach import DesiredSelector, load_desired, save_desired

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'


def _sample(n=4, angular=None):
    rng = np.random.default_rng(1)
    return FeatureSample(tuple(f's{i}' for i in range(n)), rng.normal(size=n),
                         rng.normal(size=(n, 6)), angular)


def test_desired_file_round_trip(tmp_path):
    s = _sample(3, np.array([False, True, False]))
    path = save_desired(tmp_path / 'd' / 'desired.yaml', s, 'cam')
    back = load_desired(path)
    assert back.labels == s.labels
    np.testing.assert_array_equal(back.s, s.s)
    np.testing.assert_array_equal(back.L, s.L)
    np.testing.assert_array_equal(back.angular, s.angular)
    path.write_text('format: other\n')
    with pytest.raises(ValueError, match='not a desired-features file'):
        load_desired(path)


def test_precedence_taught_over_file_over_model(tmp_path):
    model = _sample(4)
    sel = DesiredSelector('model')
    assert sel.offer_model(model) and sel.origin == 'model'
    taught = sel.teach(_sample(4))
    assert sel.origin == 'taught' and not sel.offer_model(model)
    assert sel.current is taught
    path = save_desired(tmp_path / 'x.yaml', model)
    sel = DesiredSelector('file', str(path))
    assert sel.origin == 'file' and not sel.offer_model(model)
    sel.teach(_sample(4))
    assert sel.origin == 'taught'
    sel = DesiredSelector('taught')
    assert not sel.offer_model(model) and sel.current is None
    with pytest.raises(ValueError, match='lost'):
        sel.teach(FeatureSample(model.labels, np.full(4, np.nan), model.L))
    with pytest.raises(ValueError, match='desired.file'):
        DesiredSelector('file')


def _family_and_star():
    params = load_scenario(CONFIG)['controller']
    fam = make_family('point_xy', make_target(params))
    cTo_star = pose_param(params['desired_pose'])
    fam.set_desired(cTo_star)
    return params, fam, cTo_star


@pytest.mark.parametrize('odometry', ['pose', 'commanded'])
def test_on_robot_learning_matches_the_model_based_j_plus(odometry):
    params, fam, cTo_star = _family_and_star()
    cfg = LearnConfig(n_samples=60, max_translation=0.05, max_rotation=0.05, seed=3,
                      max_linear=0.04, max_angular=0.04)
    lr = OnRobotLearner(cfg, fam.labels())
    oTc = inv(cTo_star)          # the robot's true pose
    est = np.eye(4)              # commanded-twist integration starts anywhere
    v = np.zeros(6)
    for _ in range(5000):
        est = integrate_command(est, v, 1.0)
        step = lr.step(fam.from_truth(inv(oTc)), oTc if odometry == 'pose' else est, 1.0)
        v = step.twist
        oTc = integrate_command(oTc, v, 1.0)
        if lr.finished:
            break
    assert lr.state is LearnState.DONE, lr.reason
    np.testing.assert_allclose(log_se3(inv(cTo_star) @ inv(oTc)), 0, atol=2e-3)
    J = lr.result()
    # the model-based learning of the same displacements (same seed and amplitudes)
    ref = learn_for_scenario(params, 'point_xy', n_samples=60, max_rotation=0.05,
                             max_translation=0.05, seed=3)
    rel = np.linalg.norm(J.matrix - ref.matrix) / np.linalg.norm(ref.matrix)
    assert rel < 0.02, rel
    # and both invert the interaction matrix at the goal: J⊕ L* ≈ I
    _, L_star = fam.set_desired(cTo_star)
    assert np.abs(J.matrix @ L_star - np.eye(6)).max() < 0.15
    assert J.rank == ref.rank and conditioning(J) < 1e4


def test_learning_aborts_on_feature_loss_and_on_the_bound():
    _, fam, cTo_star = _family_and_star()
    cfg = LearnConfig(n_samples=10, max_linear=0.04, max_angular=0.04)
    lr = OnRobotLearner(cfg, fam.labels())
    oTc = inv(cTo_star)
    for _ in range(3):
        step = lr.step(fam.from_truth(inv(oTc)), oTc, 1.0)
        oTc = integrate_command(oTc, step.twist, 1.0)
    step = lr.step(None, oTc, 1.0)
    assert step.state is LearnState.ABORTED and not step.twist.any()
    assert 'lost' in lr.reason
    assert not lr.step(fam.from_truth(inv(oTc)), oTc, 1.0).twist.any()   # stays stopped
    # a robot that moves 4× what it is told leaves the box: abort, zero twist
    lr = OnRobotLearner(cfg, fam.labels())
    oTc = inv(cTo_star)
    for _ in range(50):
        step = lr.step(fam.from_truth(inv(oTc)), oTc, 1.0)
        if lr.finished:
            break
        oTc = integrate_command(oTc, 4.0 * step.twist, 1.0)
    assert lr.state is LearnState.ABORTED and 'bound' in lr.reason
    assert not step.twist.any()


def _lockstep_learning(odometry, late, odo=None):
    """
    Run the learner against a model of the lockstep sim that drops late answers.

    Frame ``k`` (features of the true pose) is answered; when ``late(k)`` the
    answer comes after the sim re-sent the frame (same pose, so the same
    features, new stamp) and is dropped; otherwise it is applied for 1 s.
    Returns the learner, the odometry, the true reference and final poses, the
    largest true displacement from the reference at any frame and the largest
    error of the commanded estimate.
    """
    _, fam, cTo_star = _family_and_star()
    cfg = LearnConfig(n_samples=40, max_translation=0.05, max_rotation=0.05, seed=3,
                      max_linear=0.05, max_angular=0.04)
    lr = OnRobotLearner(cfg, fam.labels())
    odo = odo or CommandedOdometry()
    oTc = inv(cTo_star)
    T_ref = oTc.copy()
    worst = err = 0.0
    for k in range(5000):
        s = fam.from_truth(inv(oTc))
        worst = max(worst, float(np.abs(log_se3(inv(T_ref) @ oTc)).max()))
        est = odo.frame(s, 1.0)
        err = max(err, float(np.abs(log_se3(inv(inv(T_ref) @ oTc) @ est)).max()))
        step = lr.step(s, oTc if odometry == 'pose' else est, 1.0)
        odo.commanded(step.twist)
        if lr.finished:
            break
        if not late(k):
            oTc = integrate_command(oTc, step.twist, 1.0)
    return lr, odo, T_ref, oTc, worst, err


def _some_answers_late(k):
    return k % 3 == 1 or k % 7 == 2      # some frames re-sent twice in a row


@pytest.mark.parametrize('odometry', ['pose', 'commanded'])
def test_re_sent_frames_neither_advance_the_learner_nor_corrupt_the_estimate(odometry):
    lr, odo, T_ref, oTc, worst, err = _lockstep_learning(odometry, _some_answers_late)
    assert lr.state is LearnState.DONE, lr.reason
    assert len(lr.d_params) == 40
    np.testing.assert_allclose(log_se3(inv(T_ref) @ oTc), 0, atol=2e-3)
    assert worst <= 0.05 * 1.5
    # the commanded estimate is the true displacement from the reference, re-sent or not
    assert err < 1e-9 and odo.repeats > 0
    # the same samples as without any late answer
    ref_lr = _lockstep_learning(odometry, lambda k: False)[0]
    np.testing.assert_allclose(np.array(lr.d_params), np.array(ref_lr.d_params), atol=1e-12)
    np.testing.assert_allclose(np.array(lr.d_features), np.array(ref_lr.d_features),
                               atol=1e-12)


class _NaiveOdometry(CommandedOdometry):
    """The former node: every frame integrates the last command."""

    def is_repeat(self, s):
        return False


def test_integrating_the_dropped_commands_would_corrupt_the_estimate():
    _, _, _, _, _, err = _lockstep_learning('commanded', _some_answers_late, _NaiveOdometry())
    assert err > 0.01          # the estimate drifts by the dropped commands


def test_commanded_odometry_integrates_unless_the_frame_repeats():
    odo = CommandedOdometry()
    s = np.array([0.1, -0.2, 0.3])
    v = np.array([0.01, 0.0, 0.0, 0.0, 0.0, 0.02])
    np.testing.assert_array_equal(odo.frame(s, 1.0), np.eye(4))
    odo.commanded(v)
    np.testing.assert_array_equal(odo.frame(s, 1.0), np.eye(4))      # re-sent: not applied
    assert odo.repeats == 1
    np.testing.assert_allclose(odo.frame(s + 1e-3, 1.0), exp_se3(v))  # moved: applied once
    odo.commanded(np.zeros(6))
    np.testing.assert_allclose(odo.frame(s + 1e-3, 1.0), exp_se3(v))  # zero: nothing to undo
    odo.commanded(v)
    lost = np.array([np.nan, 0.0, 0.0])
    np.testing.assert_allclose(odo.frame(lost, 1.0), exp_se3(2 * v))  # lost: taken as applied
    odo.commanded(v)
    np.testing.assert_allclose(odo.frame(lost, 1.0), exp_se3(3 * v))  # NaN never repeats
    assert odo.repeats == 1


def test_a_re_sent_frame_is_answered_like_the_first_one():
    _, fam, cTo_star = _family_and_star()
    lr = OnRobotLearner(LearnConfig(n_samples=5, max_linear=0.04, max_angular=0.04),
                        fam.labels())
    oTc = inv(cTo_star)
    for _ in range(12):
        s = fam.from_truth(inv(oTc))
        first = lr.step(s, oTc, 1.0)
        state = (lr.state, lr.index, len(lr.d_params))
        again = lr.step(s, oTc, 1.0)          # the same frame, re-sent
        np.testing.assert_array_equal(again.twist, first.twist)
        assert (lr.state, lr.index, len(lr.d_params)) == state
        oTc = integrate_command(oTc, first.twist, 1.0)
    assert len(lr.d_params) >= 2


def test_twist_to_tool_frame_is_the_same_rigid_motion():
    tTc = pose_from_tu([0.1, -0.05, 0.2], [0.3, -0.2, 0.1])
    v_c = np.array([0.05, -0.02, 0.01, 0.1, 0.2, -0.3])
    v_t = twist_to_frame(v_c, tTc)
    # the tool frame moves with the camera: tTc fixed, so t' = c' cTt
    np.testing.assert_allclose(exp_se3(v_t * 0.3), tTc @ exp_se3(v_c * 0.3) @ inv(tTc),
                               atol=1e-12)


def _sim_image():
    params = load_scenario(CONFIG)
    sim = SimulationStage.from_params(params['sim_robot'])
    sim.step(np.array([0.05, -0.03, 0.1, 0.02, -0.01, 0.1]), 1.0)
    return params, sim, sim.render()


@pytest.mark.parametrize('kind,tol', [('jpeg', 0.15), ('png', 0.0)])
def test_compressed_image_gives_the_raw_image_features(kind, tol):
    pytest.importorskip('sensor_msgs')
    from vs_ros.ros.compressed import compressed_to_gray, gray_to_compressed
    params, sim, img = _sim_image()
    cTo_star = pose_param(params['feature_extractor']['desired_pose'])
    raw = make_extraction(params['feature_extractor'], sim.target, sim.camera_estimate,
                          cTo_star).process(img)
    msg = gray_to_compressed(img, kind, quality=90)
    assert len(msg.data) < img.size
    dec = compressed_to_gray(msg)
    assert dec.shape == img.shape and dec.dtype == np.uint8
    comp = make_extraction(params['feature_extractor'], sim.target, sim.camera_estimate,
                           cTo_star).process(dec)
    assert raw.valid and comp.valid
    assert np.abs(comp.values - raw.values).max() <= tol + 1e-12


def test_plumb_bob_measurements_are_undistorted_points():
    K = [500.0, 0, 320.0, 0, 505.0, 240.0, 0, 0, 1.0]
    d = [-0.25, 0.08, 0.001, -0.0005, 0.0]
    with pytest.raises(UnsupportedDistortion):
        from_camera_info_fields(640, 480, 'plumb_bob', d, K)
    cam = from_camera_info_fields(640, 480, 'plumb_bob', d, K, undistort_points=True)
    assert cam.intrinsics.fu == 500.0
    assert pinhole_distortion('plumb_bob', [0.0] * 5) is None
    P = np.array([[0.3, -0.2, 1.0], [-0.4, 0.25, 1.2], [0.0, 0.0, 2.0]])
    Km = np.array(K).reshape(3, 3)
    distorted, _ = cv2.projectPoints(P, np.zeros(3), np.zeros(3), Km, np.array(d))
    ideal = cam.project(P)
    uv = np.vstack([distorted.reshape(-1, 2), [np.nan, np.nan]])
    out = undistort_pixels(uv, K, pinhole_distortion('plumb_bob', d))
    np.testing.assert_allclose(out[:3], ideal, atol=1e-3)
    assert np.isnan(out[3]).all()


def test_stamp_sync_pairs_in_either_order():
    pytest.importorskip('sensor_msgs')
    from sensor_msgs.msg import CameraInfo, Image
    from vs_ros.ros.compressed import StampSync

    def msg(cls, t):
        m = cls()
        m.header.stamp.sec, m.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
        return m
    sync = StampSync(0.0)
    i1, c1, i2, c2 = msg(Image, 1.0), msg(CameraInfo, 1.0), msg(Image, 2.0), msg(CameraInfo, 2.0)
    assert sync.add_info(c1) == []
    assert sync.add_image(i1) == [(i1, c1)]
    assert sync.add_image(i2) == []            # its info is not there yet
    assert sync.add_info(c2) == [(i2, c2)]
    latest = StampSync(-1.0)
    latest.add_info(c1)
    assert latest.add_image(i2) == [(i2, c1)]
