"""
What the servo sees, over DDS: the extractor's overlay image, the simulator's RViz messages.

The probe plays the camera (rendered frames with synthetic stamps) or the
controller (commands answering each frame) and decodes what the node
publishes: overlay pixels at the measured and desired positions, the rate
limit counted in image time, the path pose by pose, the markers' poses.
Each test runs its nodes in its own ROS namespace; waits are on messages.
"""

from pathlib import Path
import sys

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from dds_probe import Probe  # noqa: E402, I100

from vs_ros.core.kinds import make_target  # noqa: E402
from vs_ros.core.kinds import target_shapes  # noqa: E402
from vs_ros.core.scenarios.schema import load_scenario  # noqa: E402
from vs_ros.core.stages.simulation import pose_param, SimulationStage  # noqa: E402
from vs_ros.core.vision.overlay import (CONVERGED_COLOUR, DESIRED_COLOUR,  # noqa: E402
                                        DETECTION_COLOUR, LOST_COLOUR)
from vs_ros.launcher import NodeProcesses  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'
TIMEOUT = 30.0

pytestmark = pytest.mark.dds


def _stamp(t: float):
    from builtin_interfaces.msg import Time
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


class _Camera:
    """The probe as a camera: sends a frame (image + camera_info of one stamp)."""

    def __init__(self, probe, ns):
        from sensor_msgs.msg import CameraInfo, Image
        from vs_ros.ros.camera_info import camera_info_from_model
        from vs_ros.ros.qos import SENSOR
        params = load_scenario(CONFIG)
        self.stage = SimulationStage.from_params(params['sim_robot'])
        self.info = camera_info_from_model(self.stage.camera_estimate, 'camera_optical_frame')
        self.pub_img = probe.node.create_publisher(Image, f'{ns}/camera/image_raw', SENSOR)
        self.pub_info = probe.node.create_publisher(CameraInfo, f'{ns}/camera/camera_info',
                                                    SENSOR)
        self.probe = probe
        self.ns = ns

    def send(self, t: float, image=None) -> None:
        from vs_ros.ros.conversions import numpy_to_image
        img = self.stage.render() if image is None else image
        msg = numpy_to_image(img, 'mono8')
        msg.header.stamp = _stamp(t)
        msg.header.frame_id = 'camera_optical_frame'
        self.info.header.stamp = msg.header.stamp
        self.pub_img.publish(msg)
        self.pub_info.publish(self.info)

    def frame(self, t: float, image=None, tries: int = 5):
        """Send a frame and wait for its measurement (re-sent if the best-effort image is lost)."""
        topic = f'{self.ns}/measurements'
        key = _stamp(t)
        for _ in range(tries):
            self.send(t, image)
            if self.probe.wait_for(lambda p: any(m.header.stamp == key
                                                 for _, m in p.messages(topic)), TIMEOUT / tries):
                return [m for _, m in self.probe.messages(topic) if m.header.stamp == key][-1]
        raise AssertionError(f'no measurement for the frame at t = {t}')


def _overlays(probe, ns):
    from vs_ros.ros.conversions import image_to_numpy
    return [(_key(m.header.stamp), image_to_numpy(m)) for _, m in
            probe.messages(f'{ns}/feature_extractor/overlay')]


def _key(stamp):
    return stamp.sec, stamp.nanosec


def _uv(meas_msg):
    names = list(meas_msg.name)
    pos = np.asarray(meas_msg.position, dtype=float)
    return np.array([[pos[names.index(f'p{i}.u')], pos[names.index(f'p{i}.v')]]
                     for i in range(4)])


def test_overlay_draws_detections_goal_and_status_at_its_rate(tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from sensor_msgs.msg import Image, JointState
    from vs_ros.ros.qos import RELIABLE
    ns = '/viz_overlay'
    probe = Probe()
    procs = NodeProcesses()
    try:
        probe.subscribe(JointState, f'{ns}/measurements', RELIABLE)
        probe.subscribe(Image, f'{ns}/feature_extractor/overlay', RELIABLE)
        status_pub = probe.node.create_publisher(DiagnosticArray, f'{ns}/status', RELIABLE)
        procs.start('feature_extractor', CONFIG, tmp_path,
                    ['-r', f'__ns:={ns}', '-p', 'overlay.rate_hz:=10.0'])
        cam = _Camera(probe, ns)

        def status(state, err, conv):
            arr = DiagnosticArray()
            st = DiagnosticStatus(name='vs_ros/controller')
            st.values = [KeyValue(key='status', value=state),
                         KeyValue(key='error_norm', value=repr(err)),
                         KeyValue(key='converged', value=str(conv))]
            arr.status = [st]
            status_pub.publish(arr)

        # warm up until an overlay shows the (fake) controller's CONVERGED status: both
        # subscriptions are then matched
        t, ok = 100.0, False
        for _ in range(60):
            status('converged', 1e-6, True)
            cam.frame(t)
            t += 0.1
            ov = _overlays(probe, ns)
            if ov and np.all(ov[-1][1][30:60, :120] == CONVERGED_COLOUR, axis=2).any():
                ok = True
                break
        assert ok, f'no overlay with the status after warm-up ({len(_overlays(probe, ns))})'
        status('running', 0.25, False)

        # 1 s of frames at 100 Hz in image time, rate 10 Hz: exactly the frames 0, 10, … 90
        t0 = t + 1.0
        meas = {}
        for k in range(100):
            meas[k] = cam.frame(t0 + 0.01 * k)
        cam.frame(t0 + 1.0)                         # due: its overlay arrives after the others
        last = _key(_stamp(t0 + 1.0))
        assert probe.wait_for(lambda p: any(s == last for s, _ in _overlays(p, ns)), TIMEOUT)
        stamps = {_key(_stamp(t0 + 0.01 * k)): k for k in range(100)}
        drawn = [(stamps[s], img) for s, img in _overlays(probe, ns) if s in stamps]
        assert [k for k, _ in drawn] == list(range(0, 100, 10))

        # the detections' pixels are drawn at the measured positions, the goal at the
        # desired pose's projection (the square marker's edge 7 px left of its centre)
        k, img = drawn[-1]
        assert img.shape == (480, 640, 3)
        for uv in _uv(meas[k]):
            assert tuple(img[int(round(uv[1])), int(round(uv[0]))]) == DETECTION_COLOUR
        p = load_scenario(CONFIG)['feature_extractor']
        goal = target_shapes(make_target(p), cam.stage.camera_estimate,
                             pose_param(p['desired_pose'])).points
        hits = sum(tuple(img[int(round(v)), int(round(u)) - 7]) == DESIRED_COLOUR
                   for u, v in goal)
        assert hits >= 3, goal

        # lost features (a black frame): the overlay still comes, with LOST and the goal
        black = np.zeros((480, 640), np.uint8)
        lost = cam.frame(t0 + 2.0, black)
        assert np.isnan(np.asarray(lost.position)).all()
        key = _key(_stamp(t0 + 2.0))
        assert probe.wait_for(lambda p: any(s == key for s, _ in _overlays(p, ns)), TIMEOUT)
        img = [i for s, i in _overlays(probe, ns) if s == key][0]
        assert np.all(img[:80, :160] == LOST_COLOUR, axis=2).any()
        assert np.all(img == DESIRED_COLOUR, axis=2).any()
        assert not procs.dead()
    finally:
        procs.stop_all()
        probe.close()


def test_overlay_off_by_default_costs_nothing_and_switches_on_live(tmp_path):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    from sensor_msgs.msg import Image, JointState
    from vs_ros.ros.qos import RELIABLE
    ns = '/viz_overlay_off'
    probe = Probe()
    procs = NodeProcesses()
    try:
        probe.subscribe(JointState, f'{ns}/measurements', RELIABLE)
        probe.subscribe(Image, f'{ns}/feature_extractor/overlay', RELIABLE)
        procs.start('feature_extractor', CONFIG, tmp_path, ['-r', f'__ns:={ns}'])
        cam = _Camera(probe, ns)
        node = probe.node
        # the node is up (it answers frames) and offers the topic, but draws nothing and
        # does not subscribe to the controller's status
        for k in range(20):
            cam.frame(10.0 + 0.1 * k)
        assert node.count_publishers(f'{ns}/feature_extractor/overlay') == 1
        assert node.count_subscribers(f'{ns}/status') == 0
        assert _overlays(probe, ns) == []

        cli = node.create_client(SetParameters, f'{ns}/feature_extractor/set_parameters')

        def set_param(name, **value):
            req = SetParameters.Request(parameters=[Parameter(
                name=name, value=ParameterValue(**value))])
            assert probe.call(cli, req, 2 * TIMEOUT).results[0].successful

        def set_rate(r):
            set_param('overlay.rate_hz', type=ParameterType.PARAMETER_DOUBLE, double_value=r)
        set_rate(5.0)
        assert probe.wait_for(lambda p: p.node.count_subscribers(f'{ns}/status') == 1, TIMEOUT)
        t = 20.0
        while not _overlays(probe, ns) and t < 80.0:
            cam.frame(t)
            t += 0.25
        assert _overlays(probe, ns), 'no overlay once switched on'
        assert np.all(_overlays(probe, ns)[-1][1] == DESIRED_COLOUR, axis=2).any()
        # no goal drawn when asked (a taught s* the extractor does not know)
        set_param('overlay.goal', type=ParameterType.PARAMETER_STRING, string_value='none')
        after = _key(_stamp(t))                 # frames from now on are drawn without a goal

        def new(p):
            return [img for s, img in _overlays(p, ns) if s >= after]
        while not new(probe) and t < 120.0:
            cam.frame(t)
            t += 0.25
        img = new(probe)[-1]
        assert not np.all(img == DESIRED_COLOUR, axis=2).any()
        assert np.all(img == DETECTION_COLOUR, axis=2).any()
        set_rate(0.0)
        assert probe.wait_for(lambda p: p.node.count_subscribers(f'{ns}/status') == 0, TIMEOUT)
        n = len(_overlays(probe, ns))
        for k in range(10):
            cam.frame(100.0 + k)
        assert len(_overlays(probe, ns)) == n
    finally:
        procs.stop_all()
        probe.close()


def test_sim_publishes_target_markers_frustum_and_a_path_of_every_frame(tmp_path):
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from nav_msgs.msg import Path as PathMsg
    from visualization_msgs.msg import Marker, MarkerArray
    from vs_ros.ros.conversions import msg_to_pose
    from vs_ros.ros.qos import LATCHED, RELIABLE
    ns = '/viz_sim'
    probe = Probe()
    procs = NodeProcesses()
    try:
        for typ, topic in ((PoseStamped, 'camera/pose'), (PathMsg, 'camera/path'),
                           (MarkerArray, 'camera/frustum')):
            probe.subscribe(typ, f'{ns}/{topic}', RELIABLE)
        cmd = probe.node.create_publisher(TwistStamped, f'{ns}/cmd_twist', RELIABLE)
        procs.start('sim_robot', CONFIG, tmp_path,
                    ['-r', f'__ns:={ns}', '-p', 'rviz.rate_hz:=2000.0',
                     '-p', 'rviz.path_length:=5'])
        assert probe.wait_matched(cmd, 1, TIMEOUT), 'the simulator never subscribed'
        poses = f'{ns}/camera/pose'
        # the controller's part: answer each frame with a motion, 25 frames
        for k in range(25):
            assert probe.wait_for(lambda p: len(p.messages(poses)) > k, TIMEOUT), k
            frame = probe.messages(poses)[-1][1]
            tw = TwistStamped()
            tw.header = frame.header
            tw.twist.linear.x, tw.twist.angular.z = 0.01, 0.02
            cmd.publish(tw)
        assert probe.wait_for(lambda p: len(p.messages(f'{ns}/camera/path')) >= 5, TIMEOUT)
        # the latched target markers reach a late subscriber
        probe.subscribe(MarkerArray, f'{ns}/target/markers', LATCHED)
        assert probe.wait_for(lambda p: p.messages(f'{ns}/target/markers'), TIMEOUT)
        arr = probe.messages(f'{ns}/target/markers')[-1][1]
        spheres = [m for m in arr.markers if m.type == Marker.SPHERE_LIST]
        assert len(spheres) == 1 and spheres[0].header.frame_id == 'world'
        pts = np.array([[q.x, q.y, q.z] for q in spheres[0].points])
        target = make_target(load_scenario(CONFIG)['sim_robot'])
        np.testing.assert_allclose(pts, target.points_o)
        # and the desired camera's frustum, at inv(cTo*)
        (goal,) = [m for m in arr.markers if m.ns == 'desired_camera']
        oTc_star = np.linalg.inv(pose_param(load_scenario(CONFIG)['sim_robot']['desired_pose']))
        np.testing.assert_allclose(msg_to_pose(goal.pose), oTc_star, atol=1e-9)

        # every Path is the newest ≤ 5 frames' poses, in order, one pose per frame
        frames = [m for _, m in probe.messages(poses)]
        index = {(m.header.stamp.sec, m.header.stamp.nanosec): i for i, m in enumerate(frames)}
        # (frames sent before the probe's subscription matched are not in `frames`)
        paths = [m for _, m in probe.messages(f'{ns}/camera/path')]
        assert any(len(p.poses) == 5 for p in paths)
        lengths = [len(p.poses) for p in paths]
        assert lengths == sorted(lengths)
        checked = 0
        for path in paths:
            assert 1 <= len(path.poses) <= 5 and path.header.frame_id == 'world'
            assert path.header.stamp == path.poses[-1].header.stamp
            keys = [(q.header.stamp.sec, q.header.stamp.nanosec) for q in path.poses]
            if not all(k in index for k in keys):
                continue
            ids = [index[k] for k in keys]
            assert ids == list(range(ids[0], ids[0] + len(ids)))
            if ids[-1] >= 4:
                assert len(ids) == 5                    # full once 5 frames exist
            for q, i in zip(path.poses, ids):
                np.testing.assert_allclose(msg_to_pose(q), msg_to_pose(frames[i]))
            checked += 1
        assert checked >= 3, f'{checked} of {len(paths)} paths checked'
        # the camera moved: the path is not one pose repeated
        assert np.ptp([msg_to_pose(f)[0, 3] for f in frames]) > 0

        # the frustum marker sits at the camera pose of its frame
        fr = [m for _, m in probe.messages(f'{ns}/camera/frustum')]
        assert fr
        m = fr[-1].markers[0]
        assert probe.wait_for(lambda p: any(_key(f.header.stamp) == _key(m.header.stamp)
                                            for _, f in p.messages(poses)), TIMEOUT)
        by_stamp = {_key(f.header.stamp): f for _, f in probe.messages(poses)}
        T = msg_to_pose(by_stamp[_key(m.header.stamp)])
        assert m.type == Marker.LINE_LIST and m.header.frame_id == 'world'
        np.testing.assert_allclose([m.pose.position.x, m.pose.position.y, m.pose.position.z],
                                   T[:3, 3], atol=1e-9)
        assert not procs.dead()
    finally:
        procs.stop_all()
        probe.close()
