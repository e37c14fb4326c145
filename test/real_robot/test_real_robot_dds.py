"""From simulation to a real robot, over DDS: teach, dry run, on-robot J⊕, compressed input."""

from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from rr_support import (diag_values, is_zero, Nodes, Probe, scenario,  # noqa: E402, I100
                        set_param)

from vs_ros.core.geometry.se3 import inv, log_se3, pose_error  # noqa: E402, I202
from vs_ros.core.stages.simulation import pose_param  # noqa: E402

pytestmark = pytest.mark.dds

FOUR = ('controller', 'spherical_features', 'feature_extractor', 'sim_robot')


@pytest.fixture
def rig(tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from vs_ros.ros.qos import LATCHED, RELIABLE
    probe = Probe('vs_ros_real_robot_probe')
    for msg_type, topic in ((PoseStamped, 'camera/pose'), (TwistStamped, 'cmd_twist'),
                            (TwistStamped, 'cmd_twist_dry_run'), (DiagnosticArray, 'status')):
        probe.subscribe(msg_type, topic, RELIABLE)
    # latched: the learner's final status reaches a probe that discovers it late
    probe.subscribe(DiagnosticArray, 'jplus_learner/status', LATCHED)
    nodes = Nodes(tmp_path)
    yield probe, nodes
    nodes.stop_all()
    probe.close()


def _pose(msg):
    from vs_ros.ros.conversions import msg_to_pose
    return msg_to_pose(msg)


def _stamp(msg):
    from vs_ros.ros.conversions import stamp_to_sec
    return stamp_to_sec(msg.header.stamp)


def _last_pose(probe):
    msgs = probe.messages('camera/pose')
    return _pose(msgs[-1][1]) if msgs else None


def test_dry_run_publishes_on_the_dry_run_topic_and_not_on_the_command_topic(rig, tmp_path):
    probe, nodes = rig
    cfg = scenario(tmp_path, controller={'dry_run': True})
    for n in FOUR:
        nodes.start(n, cfg)

    def moving_dry(p):
        # and poses heard: the probe may discover the simulator after the controller
        return (sum(not is_zero(m) for _, m in p.messages('cmd_twist_dry_run')) >= 10
                and len(p.messages('camera/pose')) >= 3)
    assert probe.wait_for(moving_dry, 60.0), nodes.logs()
    assert probe.messages('cmd_twist') == [], 'dry run published on cmd_twist'
    poses = [_pose(m) for _, m in probe.messages('camera/pose')]
    assert max(pose_error(T, poses[0])[0] for T in poses) == 0.0, 'the robot moved'
    frame = probe.messages('cmd_twist_dry_run')[-1][1].header.frame_id
    assert frame == 'camera_optical_frame'
    # closing the loop: commands appear on cmd_twist ...
    assert set_param(probe, 'controller', 'dry_run', False)
    assert probe.wait_for(lambda p: sum(not is_zero(m) for _, m in p.messages('cmd_twist'))
                          >= 5, 30.0)
    # ... and switching dry run back on sends one zero twist there, then nothing more
    assert set_param(probe, 'controller', 'dry_run', True)
    assert probe.wait_for(lambda p: is_zero(p.messages('cmd_twist')[-1][1]), 10.0)
    n_cmd, n_dry = len(probe.messages('cmd_twist')), len(probe.messages('cmd_twist_dry_run'))
    assert probe.wait_for(lambda p: len(p.messages('cmd_twist_dry_run')) >= n_dry + 10, 10.0)
    assert len(probe.messages('cmd_twist')) == n_cmd


def _perturb(probe, twist, steps):
    """Answer ``steps`` simulator frames with ``twist`` (lockstep: stamped like the frame)."""
    from geometry_msgs.msg import TwistStamped
    from vs_ros.ros.conversions import twist_to_msg
    from vs_ros.ros.qos import RELIABLE
    pub = probe.node.create_publisher(TwistStamped, 'cmd_twist', RELIABLE)
    # two readers: the probe's own cmd_twist subscription and the simulator's
    assert probe.wait_matched(pub, 2, 60.0), 'the simulator never subscribed to cmd_twist'
    for _ in range(steps):
        n = len(probe.messages('camera/pose'))
        assert probe.wait_for(lambda p: len(p.messages('camera/pose')) > n, 10.0)
        msg = twist_to_msg(np.asarray(twist, dtype=float), stamped=True)
        msg.header = probe.messages('camera/pose')[-1][1].header
        msg.header.frame_id = 'camera_optical_frame'
        pub.publish(msg)
    from rclpy.duration import Duration
    assert pub.wait_for_all_acked(Duration(seconds=30))   # delivered before it is destroyed
    probe.destroy_publisher(pub)


def test_teach_perturb_and_servo_back_to_the_taught_image(rig, tmp_path):
    from vs_ros.core.stages.teach import load_desired
    probe, nodes = rig
    saved = tmp_path / 'desired.yaml'
    # the robot starts away from the model's desired pose: it is taught where it stands
    # the test perturbs the robot itself, a second publisher on cmd_twist beside the
    # controller's: the simulator is told to obey both (issue 17's command authority)
    cfg = scenario(tmp_path, sim_robot={'initial_pose': [0.08, -0.05, 2.6, 0.05, -0.04, 0.3],
                                        'allow_multiple_publishers': True},
                   controller={'dry_run': True, 'desired.source': 'taught',
                               'desired.save_path': str(saved),
                               'convergence_tolerance': 1e-4,
                               # ~/teach takes features at most this old: a loaded machine
                               # can take longer than the default 0.5 s per frame
                               'feature_timeout': 5.0})
    for n in FOUR:
        nodes.start(n, cfg)
    assert probe.wait_for(lambda p: len(p.messages('cmd_twist_dry_run')) >= 3
                          and len(p.messages('camera/pose')) >= 3, 60.0), nodes.logs()
    teach = subprocess.run([sys.executable, '-m', 'vs_ros.cli', 'teach', '--save',
                            '--timeout', '60'], capture_output=True, text=True, timeout=300)
    assert teach.returncode == 0, teach.stdout + teach.stderr
    assert 'taught s*' in teach.stdout and saved.exists()
    taught = load_desired(saved)
    assert taught.s.size == 8 and taught.L.shape == (8, 6)
    T_taught = _last_pose(probe)
    _perturb(probe, [0.03, -0.02, 0.08, 0.02, 0.015, -0.1], 3)
    assert probe.wait_for(lambda p: pose_error(_last_pose(p), T_taught)[0] > 0.1, 10.0)
    t_err0, r_err0 = pose_error(_last_pose(probe), T_taught)
    # statuses answer frames by stamp: only those of frames after the perturbation count (a
    # "converged" of the taught, not yet perturbed image can still be on its way)
    t_moved = _stamp(probe.messages('camera/pose')[-1][1])
    assert set_param(probe, 'controller', 'dry_run', False)

    def after_move(p):
        return [m for _, m in p.messages('status') if _stamp(m) > t_moved]

    def converged(p):
        st = after_move(p)
        return bool(st) and diag_values(st[-1]).get('status') == 'converged'
    assert probe.wait_for(converged, 90.0), nodes.logs()
    # the pose of the frame that status answers (the probe may hear the pose after the status)
    t_conv = _stamp(after_move(probe)[-1])
    assert probe.wait_for(lambda p: _stamp(p.messages('camera/pose')[-1][1]) >= t_conv, 30.0)
    pose_at = {_stamp(m): _pose(m) for _, m in probe.messages('camera/pose')}
    t_err, r_err = pose_error(pose_at.get(t_conv, _last_pose(probe)), T_taught)
    vals = diag_values(after_move(probe)[-1])
    assert vals['desired_source'] == 'taught'
    print(f'teach: perturbed {t_err0 * 1e3:.1f} mm / {np.rad2deg(r_err0):.2f} deg, back to '
          f'{t_err * 1e3:.3f} mm / {np.rad2deg(r_err):.4f} deg of the taught pose')
    assert t_err < 2e-3 and np.rad2deg(r_err) < 0.05


def _learner_cfg(tmp_path, out, **learn):
    values = {'learn.samples': 40, 'learn.max_translation': 0.05, 'learn.max_rotation': 0.05,
              'learn.seed': 3, 'learn.odometry': 'pose', 'learn.command_dt': 1.0,
              'learn.max_linear': 0.05, 'learn.max_angular': 0.04, 'learn.output': str(out),
              # a message lost while discovery completes stalls the lockstep simulator until
              # its 1 s re-stamp: on a loaded machine that equals the default 1 s timeout
              'learn.feature_timeout': 3.0}
    values.update(learn)
    # rate_hz: the lockstep sim re-sends an unanswered frame after 0.9/rate_hz s; keep that
    # rare so every command is applied (the commanded-twist integration assumes it)
    return scenario(tmp_path, sim_robot={'initial_pose': [0.0, 0.0, 3.0, 0.0, 0.0, 0.0],
                                         'rate_hz': 2.0},
                    # one lockstep frame = 1 s of motion: a reversal moves the dots by
                    # twice the tracker's prediction error; allow for it
                    feature_extractor={'tracker.max_jump_px': 80.0},
                    jplus_learner=values)


def _learner_state(p):
    st = p.messages('jplus_learner/status')
    return diag_values(st[-1][1]) if st else {}


@pytest.mark.parametrize('odometry', ['pose', 'commanded'])
def test_on_robot_learning_in_simulation_matches_model_based_learning(rig, tmp_path, odometry):
    from vs_ros.core.kinds import make_family
    from vs_ros.core.kinds import make_target
    from vs_ros.core.learning.jplus import LearnedInverse
    from vs_ros.core.scenarios.schema import load_scenario
    from vs_ros.core.stages.learned import learn_for_scenario
    probe, nodes = rig
    out = tmp_path / 'jplus_on_robot.npz'
    cfg = _learner_cfg(tmp_path, out, **{'learn.odometry': odometry})
    for n in ('jplus_learner', 'spherical_features', 'feature_extractor', 'sim_robot'):
        nodes.start(n, cfg)
    finished = ('done', 'aborted', 'failed')
    # the final status is latched: seen however late the probe discovers the learner
    assert probe.wait_for(lambda p: _learner_state(p).get('state') in finished, 120.0), \
        nodes.logs()
    st = _learner_state(probe)
    assert st['state'] == 'done', (st, nodes.logs())
    # where the robot stopped: a frame stamped after the end (the probe may hear the sim late)
    t_done = _stamp(probe.messages('jplus_learner/status')[-1][1])
    assert probe.wait_for(lambda p: _stamp(p.messages('camera/pose')[-1][1]) > t_done
                          if p.messages('camera/pose') else False, 30.0), nodes.logs()
    J = LearnedInverse.load(out)
    params = load_scenario(cfg)['controller']
    ref = learn_for_scenario(params, 'point_xy', n_samples=40, max_rotation=0.05,
                             max_translation=0.05, seed=3)
    rel = np.linalg.norm(J.matrix - ref.matrix) / np.linalg.norm(ref.matrix)
    fam = make_family('point_xy', make_target(params))
    _, L_star = fam.set_desired(pose_param(params['desired_pose']))
    inv_err = np.abs(J.matrix @ L_star - np.eye(6)).max()
    ref_err = np.abs(ref.matrix @ L_star - np.eye(6)).max()
    back = log_se3(inv(pose_param(params['desired_pose'])) @ inv(_last_pose(probe)))
    print(f'on-robot J⊕ ({odometry}): ‖J − J_model‖/‖J_model‖ = {rel:.4f}, '
          f'max|J L* − I| = {inv_err:.4f} (model {ref_err:.4f}), rank {st["rank"]}, '
          f'cond {float(st["condition_number"]):.3g}, back within {np.abs(back).max():.2e}')
    assert J.n_samples == 40 and J.feature_labels == ref.feature_labels
    assert rel < 0.05
    assert inv_err < ref_err + 0.05
    assert np.abs(back).max() < 2e-3


def _start_on_request(probe, nodes, cfg):
    """
    Start the loop and the learner, then ``~/start`` it once the probe hears them.

    Until then the robot stays at its initial pose (the learner's reference), so
    the probe records every pose, command and status of the learning however
    slowly DDS discovery goes under load.
    """
    from std_srvs.srv import Trigger
    for n in ('jplus_learner', 'spherical_features', 'feature_extractor', 'sim_robot'):
        nodes.start(n, cfg)
    subs = {s.topic_name: s for s in probe.node.subscriptions}

    def heard(p):
        return bool(p.messages('camera/pose')) and all(
            subs[t].get_publisher_count() > 0 for t in ('/jplus_learner/status', '/cmd_twist'))
    assert probe.wait_for(heard, 60.0), nodes.logs()
    client = probe.node.create_client(Trigger, '/jplus_learner/start')
    assert probe.call(client, Trigger.Request(), 60.0, info=nodes.logs).success


def test_on_robot_learning_aborts_safely_when_features_are_lost(rig, tmp_path):
    from vs_ros.core.scenarios.schema import load_scenario
    probe, nodes = rig
    out = tmp_path / 'never.npz'
    cfg = _learner_cfg(tmp_path, out, **{'learn.samples': 200, 'learn.autostart': False})
    T0 = inv(pose_param(load_scenario(cfg)['sim_robot']['initial_pose']))
    _start_on_request(probe, nodes, cfg)
    assert probe.wait_for(lambda p: int(_learner_state(p).get('samples', 0)) >= 3, 60.0), \
        nodes.logs()
    assert set_param(probe, 'feature_extractor', 'dots.min_area', 1000000)   # dots vanish
    assert probe.wait_for(lambda p: _learner_state(p).get('state') == 'aborted', 20.0), \
        nodes.logs()
    assert 'lost' in probe.messages('jplus_learner/status')[-1][1].status[0].message
    # every command answering a frame stamped after the abort is zero (by stamp: messages of
    # two topics are not received in the order they were sent)
    t_abort = min(_stamp(m) for _, m in probe.messages('jplus_learner/status')
                  if diag_values(m).get('state') == 'aborted')

    def after(p):
        return [m for _, m in p.messages('cmd_twist') if _stamp(m) > t_abort]
    assert probe.wait_for(lambda p: len(after(p)) >= 5, 10.0), nodes.logs()
    assert all(is_zero(m) for m in after(probe))
    poses = [_pose(m) for t, m in probe.messages('camera/pose')]
    # the learner's reference is the robot's initial pose (nothing moved it before), and the
    # probe recorded the whole motion from there
    np.testing.assert_allclose(poses[0], T0, atol=1e-9)
    assert max(np.abs(log_se3(inv(T0) @ T)).max() for T in poses) <= 0.05 * 1.5 + 1e-9
    assert not out.exists()


def test_compressed_image_input_gives_the_raw_image_features(rig, tmp_path):
    from sensor_msgs.msg import CameraInfo, CompressedImage, JointState
    from vs_ros.core.cameras.camera_info import undistort_pixels
    from vs_ros.core.scenarios.schema import load_scenario
    from vs_ros.core.stages.extraction import make_extraction
    from vs_ros.core.stages.simulation import SimulationStage
    from vs_ros.ros.camera_info import camera_info_from_model
    from vs_ros.ros.compressed import gray_to_compressed
    from vs_ros.ros.qos import RELIABLE, SENSOR
    probe, nodes = rig
    cfg = scenario(tmp_path, feature_extractor={'image.transport': 'compressed'},
                   shared={'frames.camera': 'driver_cam_link'})
    nodes.start('feature_extractor', cfg)
    params = load_scenario(cfg)
    sim = SimulationStage.from_params(params['sim_robot'])
    img = sim.render()
    raw = make_extraction(params['feature_extractor'], sim.target, sim.camera_estimate,
                          pose_param(params['feature_extractor']['desired_pose'])).process(img)
    probe.subscribe(JointState, 'measurements', RELIABLE)
    probe.subscribe(CameraInfo, 'measurements/camera_info', SENSOR)
    pub_img = probe.node.create_publisher(CompressedImage, 'camera/image_raw/compressed', SENSOR)
    pub_info = probe.node.create_publisher(CameraInfo, 'camera/camera_info', SENSOR)
    info = camera_info_from_model(sim.camera_estimate, 'driver_cam_link')
    k = 0

    def frame(info_msg):
        nonlocal k
        for _ in range(5):       # best effort: resend a frame that was not answered
            k += 1
            stamp = probe.node.get_clock().now().to_msg()
            info_msg.header.stamp = stamp
            msg = gray_to_compressed(img, 'jpeg', quality=90)
            msg.header.stamp, msg.header.frame_id = stamp, 'driver_cam_link'
            pub_img.publish(msg)       # the image first: it waits for its CameraInfo
            pub_info.publish(info_msg)

            def got(p, stamp=stamp):
                return any(m.header.stamp == stamp for _, m in p.messages('measurements'))
            if probe.wait_for(got, 3.0):
                m = next(m for _, m in probe.messages('measurements')
                         if m.header.stamp == stamp)
                if np.isfinite(m.position).all():    # (lost before any CameraInfo was seen)
                    return m
        raise AssertionError(nodes.logs())
    assert probe.wait_matched(pub_img, 1, 60.0) and probe.wait_matched(pub_info, 1, 60.0), \
        nodes.logs()
    m = frame(info)
    values = np.array(m.position)
    assert m.header.frame_id == 'driver_cam_link' and np.isfinite(values).all()
    err = np.abs(values - raw.values).max()
    print(f'compressed (JPEG q=90) vs raw: max centroid difference {err:.4f} px')
    assert err < 0.15
    # a plumb_bob camera: the centroids are undistorted (not the image) and the
    # CameraInfo of the measurements has d = 0
    info.d = [-0.2, 0.05, 0.0, 0.0, 0.0]
    m = frame(info)
    expect = undistort_pixels(raw.values.reshape(-1, 2), list(info.k), np.array(info.d))
    assert np.abs(np.array(m.position) - expect.ravel()).max() < 0.15
    assert probe.wait_for(lambda p: any(not any(mi.d) and mi.header.stamp == m.header.stamp
                                        for _, mi in p.messages('measurements/camera_info')),
                          5.0)
