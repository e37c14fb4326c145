"""
A recorded video as the camera, over DDS: video_camera → feature_extractor → features → dry run.

The video is the simulator's four-dot scene under a hand-held-like motion,
written as Motion-JPEG in the test's folder, with the scenario's camera as a
``camera_calibration`` YAML.  The ``video_camera`` node plays it; the
extractor, ``spherical_features`` and the controller run with
``config/real_robot_template.yaml`` (desired depth: there is no pose; dry
run), as the README's "Real footage" commands do.  Checked: the images and CameraInfo as
published, every measurement on the dots of one frame of the video and in
the video's order, twists on ``cmd_twist_dry_run`` only, the overlay drawing
the tracked dots, and the camera node exiting (status 0) after the last
frame.  Waits are on messages and on the process, never on fixed times.
"""

from pathlib import Path
import subprocess
import sys

import cv2
import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).parent))

from dds_probe import Probe, wait_until  # noqa: E402, I100

from vs_ros.core.cameras.camera_info import to_camera_info_fields  # noqa: E402
from vs_ros.core.geometry import se3  # noqa: E402
from vs_ros.core.scenarios.schema import load_scenario  # noqa: E402
from vs_ros.core.stages.simulation import SimulationStage  # noqa: E402
from vs_ros.core.vision.overlay import DETECTION_COLOUR  # noqa: E402
from vs_ros.launcher import (child_environment, namespaced_parameter_file,  # noqa: E402
                             NodeProcesses)

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'
REAL_TEMPLATE = ROOT / 'config' / 'real_robot_template.yaml'
TWIST = np.array([0.04, -0.03, 0.05, 0.02, -0.03, 0.15])
FRAMES = 30
TIMEOUT = 60.0

pytestmark = pytest.mark.dds


def _recording(folder: Path):
    """Write the video and its calibration; return their paths, the truth and the camera K."""
    sim = SimulationStage.from_params(load_scenario(CONFIG)['sim_robot'])
    video = folder / 'hand_held.avi'
    w = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*'MJPG'), 12.5, (640, 480))
    truth = []
    for _ in range(FRAMES):
        img = sim.render()
        truth.append(sim.camera.project(sim.target.camera_points(se3.inv(sim.pose))))
        w.write(cv2.cvtColor(img, cv2.COLOR_GRAY2BGR))
        sim.step(TWIST, 0.1)
    w.release()
    f = to_camera_info_fields(sim.camera_estimate)
    calib = folder / 'camera.yaml'
    calib.write_text(yaml.safe_dump({
        'image_width': f['width'], 'image_height': f['height'], 'camera_name': 'sim',
        'camera_matrix': {'rows': 3, 'cols': 3, 'data': f['k']},
        'distortion_model': f['distortion_model'],
        'distortion_coefficients': {'rows': 1, 'cols': len(f['d']), 'data': f['d']},
        'rectification_matrix': {'rows': 3, 'cols': 3, 'data': f['r']},
        'projection_matrix': {'rows': 3, 'cols': 4, 'data': f['p']}}))
    return video, calib, np.array(truth), f['k']


def _uv(msg):
    names = list(msg.name)
    pos = np.asarray(msg.position, dtype=float)
    return np.array([[pos[names.index(f'p{i}.u')], pos[names.index(f'p{i}.v')]]
                     for i in range(4)])


def _key(stamp):
    return stamp.sec, stamp.nanosec


def _twist(m):
    t = m.twist
    return np.array([t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y,
                     t.angular.z])


def _start_chain(probe, procs, ns: str, cfg: Path, tmp_path: Path, extra: list) -> None:
    """Subscribe the probe to the chain's topics in ``ns``, then start the three nodes."""
    from geometry_msgs.msg import TwistStamped
    from sensor_msgs.msg import CameraInfo, Image, JointState
    from vs_ros.ros.qos import RELIABLE, SENSOR
    for topic, kind, qos in (('measurements', JointState, RELIABLE),
                             ('cmd_twist_dry_run', TwistStamped, RELIABLE),
                             ('cmd_twist', TwistStamped, RELIABLE),
                             ('feature_extractor/overlay', Image, RELIABLE),
                             ('camera/image_raw', Image, SENSOR),
                             ('camera/camera_info', CameraInfo, SENSOR)):
        probe.subscribe(kind, f'{ns}/{topic}', qos)
    for node in ('feature_extractor', 'spherical_features', 'controller'):
        procs.start(node, cfg, tmp_path, extra)


def test_a_video_drives_the_nodes_in_dry_run_with_the_overlay(tmp_path):
    from vs_ros.ros.conversions import image_to_numpy
    video, calib, truth, k = _recording(tmp_path)
    ns = '/video_cam'
    extra = ['-r', f'__ns:={ns}']
    # the README's real-footage chain: the real-robot template (dry run, desired depth), the
    # overlay on, and the video camera's parameters, in the nodes' sections for this namespace
    cfg = namespaced_parameter_file(REAL_TEMPLATE, ns, tmp_path, {
        'feature_extractor': {'overlay.rate_hz': 100.0},
        'video_camera': {'source': str(video), 'camera_info_file': str(calib),
                         'rate_hz': 15.0, 'wait_for_subscribers': 2}})
    probe = Probe()
    procs = NodeProcesses()
    try:
        _start_chain(probe, procs, ns, cfg, tmp_path, extra)
        assert probe.wait_heard(f'{ns}/measurements', f'{ns}/cmd_twist_dry_run',
                                f'{ns}/feature_extractor/overlay', timeout=TIMEOUT), \
            'the nodes did not come up'
        # two subscribers on the camera topics: the extractor and the probe
        cam = procs.start('video_camera', cfg, tmp_path, extra)
        assert wait_until(lambda: cam.poll() is not None, TIMEOUT), 'the camera never ended'
        assert cam.returncode == 0
        images = probe.messages(f'{ns}/camera/image_raw')
        assert images, 'no image reached the probe'
        last = _key(images[-1][1].header.stamp)

        def answered(p):
            return any(_key(m.header.stamp) == last
                       for _, m in p.messages(f'{ns}/cmd_twist_dry_run'))
        assert probe.wait_for(answered, TIMEOUT), 'the last frame got no dry-run twist'
    finally:
        procs.stop_all()
        probe.close()

    img = images[0][1]
    assert (img.encoding, img.width, img.height) == ('mono8', 640, 480)
    assert img.header.frame_id == 'camera_optical_frame'
    info = probe.messages(f'{ns}/camera/camera_info')[0][1]
    assert list(info.k) == pytest.approx(k) and info.header.frame_id == 'camera_optical_frame'
    assert len(images) <= FRAMES
    # every measurement: the four dots of one video frame, in the video's order
    meas = sorted((m for _, m in probe.messages(f'{ns}/measurements')),
                  key=lambda m: _key(m.header.stamp))
    assert len(meas) >= 3, len(meas)      # newest image first: a loaded machine skips some
    frames_seen = []
    for m in meas:
        uv = _uv(m)
        assert np.isfinite(uv).all(), 'a dot was lost'
        err = [np.abs(uv - t).max() for t in truth]
        i = int(np.argmin(err))
        assert err[i] < 0.5, (i, err[i])        # JPEG: a few tenths of a pixel
        frames_seen.append(i)
    assert frames_seen == sorted(frames_seen) and frames_seen[-1] == FRAMES - 1
    # the servo ran in dry run: twists there, none (or only zero ones) on cmd_twist
    dry = [_twist(m) for _, m in probe.messages(f'{ns}/cmd_twist_dry_run')]
    assert dry and all(np.isfinite(t).all() for t in dry)
    assert max(np.abs(t).max() for t in dry) > 1e-4
    assert all(not np.any(_twist(m)) for _, m in probe.messages(f'{ns}/cmd_twist'))
    # the overlay shows the tracked dots where they were measured
    by_stamp = {_key(m.header.stamp): _uv(m) for m in meas}
    checked = 0
    for _, ov in probe.messages(f'{ns}/feature_extractor/overlay'):
        uv = by_stamp.get(_key(ov.header.stamp))
        if uv is None:
            continue
        rgb = image_to_numpy(ov)
        for u, v in np.rint(uv).astype(int):
            assert tuple(rgb[v, u]) == DETECTION_COLOUR
        checked += 1
    assert checked >= 1, 'no overlay of a measured frame'


def _camera_cli(*args):
    return subprocess.Popen([sys.executable, '-m', 'vs_ros.cli', 'camera', *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=child_environment(), start_new_session=True)


def test_vs_ros_camera_plays_a_glob_in_order_and_loops(tmp_path):
    """``vs-ros camera 'dir/*.png'``: every frame once, in name order; --loop starts again."""
    from sensor_msgs.msg import CameraInfo, Image
    from vs_ros.ros.conversions import image_to_numpy
    from vs_ros.ros.qos import SENSOR
    for i in (1, 2, 10):                       # name order: 1, 2, 10
        img = np.zeros((60, 80, 3), np.uint8)
        img[:, :, 2] = 25 * i                  # red level says which frame it is
        cv2.imwrite(str(tmp_path / f'f{i}.png'), img)
    ns = '/video_cli'
    probe = Probe()
    proc = None
    try:
        probe.subscribe(Image, f'{ns}/camera/image_raw', SENSOR)
        probe.subscribe(CameraInfo, f'{ns}/camera/camera_info', SENSOR)
        proc = _camera_cli(tmp_path / 'f*.png', '--rate', 20, '--namespace', ns,
                           '--wait-for-subscribers', 1)
        out, err = proc.communicate(timeout=TIMEOUT)
        assert proc.returncode == 0, err
        assert probe.wait_for(lambda p: len(p.messages(f'{ns}/camera/image_raw')) >= 3,
                              TIMEOUT)
        got = [image_to_numpy(m) for _, m in probe.messages(f'{ns}/camera/image_raw')]
        msg = probe.messages(f'{ns}/camera/image_raw')[0][1]
        assert msg.encoding == 'bgr8' and (msg.width, msg.height) == (80, 60)
        assert [int(g[0, 0, 2]) for g in got] == [25, 50, 250]
        assert 'end of' in err and '3 frames published' in err
        proc = _camera_cli(tmp_path / 'f*.png', '--rate', 50, '--namespace', ns, '--loop')
        n0 = len(probe.messages(f'{ns}/camera/image_raw'))
        assert probe.wait_for(
            lambda p: len(p.messages(f'{ns}/camera/image_raw')) >= n0 + 7, TIMEOUT), \
            'a looping camera stopped'
        reds = [int(image_to_numpy(m)[0, 0, 2])
                for _, m in probe.messages(f'{ns}/camera/image_raw')[n0:]]
        start = reds.index(25)
        assert reds[start:start + 4] == [25, 50, 250, 25]
    finally:
        if proc is not None and proc.poll() is None:
            import os
            import signal
            os.killpg(proc.pid, signal.SIGINT)
            proc.wait(10)
        probe.close()
    assert proc.returncode == 0


@pytest.mark.parametrize('make, words', [
    (lambda p: p, 'no image files'),
    (lambda p: (p / 'x.avi').write_bytes(b'garbage' * 50) and p / 'x.avi', 'cannot read'),
    (lambda p: p / 'none*.png', 'no file matches'),
])
def test_vs_ros_camera_bad_input_is_one_line(tmp_path, make, words):
    proc = _camera_cli(make(tmp_path))
    out, err = proc.communicate(timeout=TIMEOUT)
    lines = [x for x in err.strip().splitlines() if x.strip()]
    assert proc.returncode == 2 and len(lines) == 1 and words in lines[0], err


REAL_VIDEO = ROOT / 'test' / 'data' / 'video' / 'cube.mpeg'


def _twelve_dot_config(path: Path) -> Path:
    """Write the cube.mpeg target: 12 dots on the border of a 4 × 4 grid (ids clockwise)."""
    s = 0.03                                           # spacing (m); depth is not checked
    ring = [(-1.5, -1.5), (-0.5, -1.5), (0.5, -1.5), (1.5, -1.5), (1.5, -0.5), (1.5, 0.5),
            (1.5, 1.5), (0.5, 1.5), (-0.5, 1.5), (-1.5, 1.5), (-1.5, 0.5), (-1.5, -0.5)]
    pts = [float(v) for x, y in ring for v in (x * s, y * s, 0.0)]
    doc = {'/**': {'ros__parameters': {'target.type': 'points', 'target.points': pts,
                                       'desired_pose': [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]}},
           # sections for the node in any namespace (a plain `controller:` is /controller only)
           '/**/feature_extractor': {'ros__parameters': {'extractor': 'dots',
                                                         'overlay.rate_hz': 100.0}},
           '/**/spherical_features': {'ros__parameters': {'feature': 'point_xy',
                                                          'depth.source': 'desired'}},
           '/**/controller': {'ros__parameters': {'dry_run': True}}}
    path.write_text(yaml.safe_dump(doc))
    return path


def test_the_real_video_runs_through_the_nodes(tmp_path):
    """The cube.mpeg of ViSP at its own 25 fps: every node answers real frames, 12 dots each."""
    cfg = _twelve_dot_config(tmp_path / 'cube.yaml')
    ns = '/video_real'
    extra = ['-r', f'__ns:={ns}']
    probe = Probe()
    procs = NodeProcesses()
    try:
        _start_chain(probe, procs, ns, cfg, tmp_path, extra)
        assert probe.wait_heard(f'{ns}/measurements', f'{ns}/feature_extractor/overlay',
                                timeout=TIMEOUT), 'the nodes did not come up'
        cam = procs.start('video_camera', cfg, tmp_path, extra + [
            '-p', f'source:={REAL_VIDEO}', '-p', 'wait_for_subscribers:=2'])
        assert wait_until(lambda: cam.poll() is not None, TIMEOUT), 'the camera never ended'
        assert cam.returncode == 0
        images = probe.messages(f'{ns}/camera/image_raw')
        assert images, 'no image reached the probe'
        last = _key(images[-1][1].header.stamp)
        assert probe.wait_for(lambda p: any(_key(m.header.stamp) == last for _, m in
                                            p.messages(f'{ns}/measurements')), TIMEOUT)
    finally:
        procs.stop_all()
        probe.close()
    log = (tmp_path / 'video_camera.log').read_text()
    assert 'at 25 Hz' in log and 'end of' in log and '79 frames published' in log
    img = images[0][1]
    assert (img.encoding, img.width, img.height) == ('mono8', 384, 288)
    info = probe.messages(f'{ns}/camera/camera_info')[0][1]
    assert list(info.k) == [384.0, 0.0, 191.5, 0.0, 384.0, 143.5, 0.0, 0.0, 1.0]
    meas = [m for _, m in probe.messages(f'{ns}/measurements')]
    # the extractor keeps the newest image (depth 1): a slow frame skips the next ones, so the
    # count depends on the machine; each answered frame is newer than the previous one
    assert len(meas) >= 3
    stamps = [_key(m.header.stamp) for m in meas]
    assert stamps == sorted(set(stamps))
    labels = [f'p{i}.{c}' for i in range(12) for c in 'uv']
    assert all(list(m.name) == labels for m in meas)
    overlays = [m for _, m in probe.messages(f'{ns}/feature_extractor/overlay')]
    assert overlays and all((o.width, o.height, o.encoding) == (384, 288, 'rgb8')
                            for o in overlays)
    assert all(not np.any(_twist(m)) for _, m in probe.messages(f'{ns}/cmd_twist'))
    assert all(np.isfinite(_twist(m)).all() for _, m in probe.messages(f'{ns}/cmd_twist_dry_run'))


def test_live_parameters_loop_off_ends_the_pass_and_bad_values_are_refused(tmp_path):
    """``loop`` off at run time: the pass ends and the node exits 0; bad values are refused."""
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    from sensor_msgs.msg import CameraInfo, Image
    from vs_ros.ros.conversions import image_to_numpy
    from vs_ros.ros.qos import SENSOR
    for i in range(3):
        cv2.imwrite(str(tmp_path / f'f{i}.png'), np.full((40, 50), 60 * (i + 1), np.uint8))
    ns = '/video_live'
    cfg = namespaced_parameter_file(REAL_TEMPLATE, ns, tmp_path, {'video_camera': {
        'source': str(tmp_path), 'loop': True, 'rate_hz': 30.0, 'wait_for_subscribers': 1}})
    probe = Probe()
    procs = NodeProcesses()
    try:
        probe.subscribe(Image, f'{ns}/camera/image_raw', SENSOR)
        probe.subscribe(CameraInfo, f'{ns}/camera/camera_info', SENSOR)
        cam = procs.start('video_camera', cfg, tmp_path, ['-r', f'__ns:={ns}'])
        assert probe.wait_for(lambda p: len(p.messages(f'{ns}/camera/image_raw')) >= 4,
                              TIMEOUT), 'a looping camera published fewer than 4 frames'
        client = probe.node.create_client(SetParameters, f'{ns}/video_camera/set_parameters')

        def param(name, **value):
            return Parameter(name=name, value=ParameterValue(**value))
        dbl, strt = ParameterType.PARAMETER_DOUBLE, ParameterType.PARAMETER_STRING
        for p, fragment in ((param('rate_hz', type=dbl, double_value=-2.0), 'rate_hz'),
                            (param('rate_hz', type=dbl, double_value=5000.0), 'rate_hz'),
                            (param('source', type=strt, string_value='x.avi'), 'read-only')):
            res = probe.call(client, SetParameters.Request(parameters=[p]))
            assert not res.results[0].successful and fragment in res.results[0].reason
        assert cam.poll() is None, 'a refused value stopped the camera'
        res = probe.call(client, SetParameters.Request(parameters=[
            param('loop', type=ParameterType.PARAMETER_BOOL, bool_value=False)]))
        assert res.results[0].successful
        assert wait_until(lambda: cam.poll() is not None, TIMEOUT), 'the camera did not stop'
        assert cam.returncode == 0
    finally:
        procs.stop_all()
        probe.close()
    levels = [int(image_to_numpy(m).reshape(40, 50)[0, 0])
              for _, m in probe.messages(f'{ns}/camera/image_raw')]
    assert set(levels) <= {60, 120, 180} and levels[-1] == 180     # the pass ran to its end
    assert levels[:3] == [60, 120, 180]
