"""
Fuzzed images, CameraInfo and measurements sent to the running extraction nodes.

feature_extractor, spherical_features and controller run as processes; the
test node plays the camera (CameraInfo, Image and ground-truth pose with one
stamp) or the extractor (``measurements``).  For every crafted message the
answer of the same stamp is awaited downstream: lost measurements, lost
features and a zero twist — never a twist computed from bad data — and the
nodes stay alive, each cause logged once.
"""

import itertools
import math
import re
import time

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from rel_support import (config_with, is_zero, make_stamp, Nodes, record_case, RelProbe,
                         stamp_key)

from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.simulation import SimulationStage

pytestmark = pytest.mark.dds

EXAMPLES = 40
NODES3 = ('controller', 'spherical_features', 'feature_extractor')


def cause(line: str) -> str:
    """Return a log line's cause: numbers and quoted values removed ("once per cause")."""
    line = line.split(']: ', 1)[-1]
    return re.sub(r"'[^']*'?|\d+", '#', line)[:60]


class CameraRig:
    """Three node processes fed by the test node, which records their outputs per stamp."""

    def __init__(self, tmp_path, feature_timeout=60.0):
        from geometry_msgs.msg import PoseStamped, TwistStamped
        from sensor_msgs.msg import CameraInfo, Image, JointState
        from vs_ros.ros.camera_info import camera_info_from_model
        from vs_ros.ros.conversions import numpy_to_image, pose_to_msg
        from vs_ros.ros.qos import RELIABLE, SENSOR
        cfg = config_with(tmp_path, controller={'feature_timeout': feature_timeout})
        sim = SimulationStage.from_params(load_scenario(cfg)['sim_robot'])
        self.image = numpy_to_image(sim.render(), 'mono8')
        self.info = camera_info_from_model(sim.camera_estimate, 'camera_optical_frame')
        self.pose = pose_to_msg(sim.pose)
        self.probe = RelProbe('rel_camera_probe')
        for t, topic in ((JointState, 'measurements'), (JointState, 'features'),
                         (TwistStamped, 'cmd_twist')):
            self.probe.subscribe(t, topic, RELIABLE)
        self.pub_info = self.probe.publisher(CameraInfo, 'camera/camera_info', SENSOR)
        self.pub_image = self.probe.publisher(Image, 'camera/image_raw', SENSOR)
        self.pub_pose = self.probe.publisher(PoseStamped, 'camera/pose', RELIABLE)
        self.pub_meas = self.probe.publisher(JointState, 'measurements', RELIABLE)
        self.nodes = Nodes(cfg, tmp_path)
        self.nodes.up(*NODES3)
        self._t = itertools.count()
        self.t0 = time.time()
        for pub in (self.pub_info, self.pub_image, self.pub_pose):
            assert self.probe.wait_matched(pub, 1, 60.0), 'nodes never subscribed'
        # measurements: the probe's own subscription and spherical_features'
        assert self.probe.wait_matched(self.pub_meas, 2, 60.0), 'spherical_features never ' \
            'subscribed'

    def stamp(self):
        """Return a new stamp, 1 ms after the previous one."""
        return make_stamp(self.t0 + 1e-3 * next(self._t))

    def by_stamp(self, topic, stamp):
        """Return the messages on ``topic`` with header ``stamp``."""
        k = stamp_key(stamp)
        return [m for _, m in self.probe.messages(topic) if stamp_key(m.header.stamp) == k]

    def frame(self, image=None, info=None, tries=5, wait=4.0):
        """Publish CameraInfo, pose and image with one stamp; return (stamp, meas, twist)."""
        for _ in range(tries):
            stamp = self.stamp()
            for pub, msg in ((self.pub_info, info or self.info), (self.pub_pose, self.pose),
                             (self.pub_image, image or self.image)):
                msg.header.stamp = stamp
                pub.publish(msg)
            if self.probe.wait_for(lambda p: self.by_stamp('cmd_twist', stamp)
                                   and self.by_stamp('measurements', stamp)
                                   and self.by_stamp('features', stamp), wait):
                return stamp, self.by_stamp('measurements', stamp)[0], \
                    self.by_stamp('cmd_twist', stamp)[0]
        raise AssertionError('no answer to a frame (best-effort image lost every time?)\n'
                             + '\n'.join(self.nodes.log(n)[-1500:] for n in NODES3))

    def close(self):
        """Stop the nodes and the probe."""
        self.nodes.stop_all()
        self.probe.close()


@pytest.fixture(scope='module')
def rig(tmp_path_factory):
    r = CameraRig(tmp_path_factory.mktemp('camera'))
    yield r
    r.close()


def _all_nan(msg) -> bool:
    return len(msg.position) > 0 and all(math.isnan(v) for v in msg.position)


def _bad_info(rig, kind):
    from rclpy.serialization import deserialize_message, serialize_message
    msg = deserialize_message(serialize_message(rig.info), type(rig.info))
    k = list(msg.k)
    if kind == 'zero_fx':
        k[0] = 0.0
    elif kind == 'zero_fy':
        k[4] = 0.0
    elif kind == 'negative_f':
        k[0] = -500.0
    elif kind == 'nan_k':
        k[2] = math.nan
    elif kind == 'unknown_model':
        msg.distortion_model = 'rational_polynomial_v9'
    elif kind == 'zero_size':
        msg.width = msg.height = 0
    msg.k = k
    return msg


INFO_KINDS = ('zero_fx', 'zero_fy', 'negative_f', 'nan_k', 'unknown_model', 'zero_size')


def test_bad_camera_info_is_rejected_logged_once_and_no_twist_is_computed(rig):
    # runs first: no valid CameraInfo has been seen yet
    for _ in range(2):
        for kind in INFO_KINDS:
            _, meas, twist = rig.frame(info=_bad_info(rig, kind))
            assert is_zero(twist), kind
    for node in ('feature_extractor', 'spherical_features'):
        lines = [ln for ln in rig.nodes.log(node).splitlines() if 'rejected camera_info' in ln]
        assert lines, node
        counts = {}
        for ln in lines:
            counts[cause(ln)] = counts.get(cause(ln), 0) + 1
        assert all(c == 1 for c in counts.values()), (node, counts)
    # a good CameraInfo is accepted afterwards, and a bad one after a good one stops the loop
    _, meas, twist = rig.frame()
    assert not _all_nan(meas) and not is_zero(twist), rig.nodes.log('spherical_features')
    _, _, twist = rig.frame(info=_bad_info(rig, 'zero_fx'))
    assert is_zero(twist)
    # ... until the good one is back (the node must not keep the rejected state)
    _, meas, twist = rig.frame()
    assert not is_zero(twist), 'features never recover after a rejected CameraInfo'
    record_case('malformed CameraInfo (zero/negative/NaN focal, unknown model, '
                'zero size)',
                'rejected, logged once per cause, zero twist, recovers',
                f'{len(INFO_KINDS)} kinds × 2: zero twists; extractor {len(counts)} causes '
                'logged once each; good CameraInfo after a bad one: loop resumes')


ENCODINGS = ['mono8', 'mono16', 'rgb8', 'bgr8', 'rgba8', '32FC1', 'yuv422', 'bayer_rggb8',
             '', '8UC2', 'jpeg', 'mono8 ']


SIZES = [(0, 0), (0, 8), (8, 0), (1, 1), (7, 5), (640, 240), (640, 1)]


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(enc=st.sampled_from(ENCODINGS), size=st.sampled_from(SIZES),
       step_delta=st.integers(-3, 5), data_delta=st.integers(-64, 8),
       big=st.booleans())
def test_malformed_images_give_lost_measurements_and_a_zero_twist(
        rig, enc, size, step_delta, data_delta, big):
    from sensor_msgs.msg import Image
    w, h = size
    img = Image()
    img.width, img.height, img.encoding, img.is_bigendian = w, h, enc, int(big)
    img.step = max(0, w * 2 + step_delta)      # right for 16-bit single channel only
    img.data = bytes(max(0, img.step * h + data_delta))
    stamp, meas, twist = rig.frame(image=img)
    assert _all_nan(meas), (enc, size, img.step, len(img.data))
    feats = rig.by_stamp('features', stamp)
    assert feats and _all_nan(feats[0])
    assert is_zero(twist)
    assert all(rig.nodes.alive(n) for n in NODES3)


def test_image_errors_logged_once_per_cause_and_nodes_answer_after(rig):
    stamp, meas, twist = rig.frame()
    assert not _all_nan(meas) and not is_zero(twist)
    lines = [ln for ln in rig.nodes.log('feature_extractor').splitlines()
             if 'image rejected' in ln]
    counts = {}
    for ln in lines:
        counts[cause(ln)] = counts.get(cause(ln), 0) + 1
    assert lines and all(c == 1 for c in counts.values()), counts
    for n in NODES3:
        assert 'Traceback' not in rig.nodes.log(n), rig.nodes.log(n)[-3000:]
    record_case('malformed images (hypothesis: encodings, zero size, wrong step, short data)',
                'lost measurements, zero twist, one log line per cause, nodes alive',
                f'{EXAMPLES} examples: all lost, zero twists; {len(lines)} log lines for '
                f'{len(counts)} causes; valid frame answered after')


MEAS_KINDS = ('nan', 'inf', 'short', 'labels', 'quality_len', 'quality_zero', 'names_len',
              'empty')


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(kind=st.sampled_from(MEAS_KINDS), index=st.integers(0, 100),
       label=st.text(min_size=1, max_size=6), offset=st.floats(-50, 50))
def test_malformed_measurements_give_lost_features_and_a_zero_twist(
        rig, kind, index, label, offset):
    from vs_ros.ros.conversions import features_to_msg
    if not hasattr(rig, 'good_meas'):
        rig.good_meas = rig.by_stamp('measurements', rig.frame()[0])[0]
    good = rig.good_meas
    n = len(good.position)
    pos = list(np.asarray(good.position) + offset)
    names, q = list(good.name), list(good.velocity)
    i = index % n
    if kind == 'nan':
        pos[i] = math.nan
    elif kind == 'inf':
        pos[i] = math.inf
    elif kind == 'short':
        pos, names, q = pos[:i], names[:i], q[:i]
    elif kind == 'labels':
        if names[i] == label:
            return
        names[i] = label
    elif kind == 'quality_len':
        q = q[:max(1, i)]
    elif kind == 'quality_zero':
        q[i] = 0.0
    elif kind == 'names_len':
        names = names[:i]
    else:
        pos, names, q = [], [], []
    msg = features_to_msg(names, pos, velocity=q if q else None)
    stamp = rig.stamp()
    msg.header.stamp = stamp
    rig.pub_meas.publish(msg)
    assert rig.probe.wait_for(lambda p: rig.by_stamp('cmd_twist', stamp)
                              and rig.by_stamp('features', stamp), 10.0), kind
    assert _all_nan(rig.by_stamp('features', stamp)[0]), kind
    assert is_zero(rig.by_stamp('cmd_twist', stamp)[0]), kind
    assert all(rig.nodes.alive(nd) for nd in NODES3)


def test_measurement_errors_logged_once_per_cause(rig):
    lines = [ln for ln in rig.nodes.log('spherical_features').splitlines()
             if 'features not computed' in ln]
    counts = {}
    for ln in lines:
        counts[cause(ln)] = counts.get(cause(ln), 0) + 1
    assert lines and all(c == 1 for c in counts.values()), counts
    stamp, meas, twist = rig.frame()
    assert not is_zero(twist)
    record_case('malformed measurements (hypothesis: NaN/inf, wrong length, labels, quality)',
                'lost features, zero twist, one log line per cause, node alive',
                f'{EXAMPLES} examples: all lost, zero twists; {len(lines)} log lines for '
                f'{len(counts)} causes; valid frame answered after')
