"""Message ↔ numpy conversions: step, endianness, encodings, and malformed images."""

import numpy as np
import pytest

pytest.importorskip('sensor_msgs')

from geometry_msgs.msg import Twist, TwistStamped  # noqa: E402, I100
from hypothesis import given, settings, strategies as st  # noqa: E402
from sensor_msgs.msg import Image  # noqa: E402

from vs_ros.core.geometry import se3  # noqa: E402
from vs_ros.ros.conversions import (features_to_msg, image_to_numpy, ImageFormatError,  # noqa
                                    msg_to_features, msg_to_pose, msg_to_twist, numpy_to_image,
                                    pose_to_msg, twist_to_msg)


def _raw(h, w, encoding, step, data, big=0):
    m = Image()
    m.height, m.width, m.encoding, m.step, m.is_bigendian = h, w, encoding, step, big
    m.data = bytes(data)
    return m


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 20), st.integers(1, 20), st.integers(0, 7),
       st.sampled_from(['mono8', 'rgb8', 'bgr8', 'mono16', 'rgba8']))
def test_padded_rows_are_honoured(h, w, pad, enc):
    ch = {'mono8': 1, 'rgb8': 3, 'bgr8': 3, 'mono16': 1, 'rgba8': 4}[enc]
    dt = np.uint16 if enc == 'mono16' else np.uint8
    img = np.random.default_rng(h * 31 + w).integers(0, 255, size=(h, w, ch)).astype(dt)
    row = img.reshape(h, -1).view(np.uint8)
    step = row.shape[1] + pad * np.dtype(dt).itemsize
    buf = np.full((h, step), 0xAB, np.uint8)
    buf[:, :row.shape[1]] = row
    out = image_to_numpy(_raw(h, w, enc, step, buf.tobytes()))
    assert np.array_equal(out, img[:, :, 0] if ch == 1 else img)


def test_big_endian_mono16():
    img = np.array([[1, 256], [4095, 65535]], dtype=np.uint16)
    m = _raw(2, 2, 'mono16', 4, img.astype('>u2').tobytes(), big=1)
    assert np.array_equal(image_to_numpy(m), img)


def test_round_trip_through_numpy_to_image():
    img = np.arange(12, dtype=np.uint8).reshape(3, 4)
    assert np.array_equal(image_to_numpy(numpy_to_image(img, 'mono8')), img)


@pytest.mark.parametrize('h, w, enc, step, n, fragment', [
    (0, 4, 'mono8', 4, 0, 'empty'),
    (2, 4, 'mono8', 3, 8, 'smaller than a row'),
    (2, 4, 'mono8', 4, 7, 'expected step'),
    (2, 4, 'yuv422', 8, 16, 'unsupported encoding'),
    (2, 2, 'mono16', 5, 10, 'multiple'),
    (2, 4, 'rgb8', 4, 8, 'smaller than a row'),
])
def test_malformed_images_raise_clear_errors(h, w, enc, step, n, fragment):
    with pytest.raises(ImageFormatError, match=fragment):
        image_to_numpy(_raw(h, w, enc, step, bytes(n)))


def test_twist_and_pose_round_trips():
    v = np.array([0.1, -0.2, 0.3, -0.4, 0.5, -0.6])
    assert np.allclose(msg_to_twist(twist_to_msg(v)), v)
    assert isinstance(twist_to_msg(v, stamped=False), Twist)
    assert isinstance(twist_to_msg(v), TwistStamped)
    for th in (0.0, 1.0, np.pi - 1e-9, np.pi):
        T = se3.pose_from_tu([1, 2, 3], th * np.array([0.6, 0.0, 0.8]))
        assert np.allclose(msg_to_pose(pose_to_msg(T)), T, atol=1e-9)


def test_features_round_trip_keeps_labels_values_and_matrix():
    L = np.arange(48.0).reshape(8, 6)
    msg = features_to_msg([f'x{i}' for i in range(8)], np.arange(8.0), effort=L)
    labels, s, vel, eff = msg_to_features(msg)
    assert labels == tuple(f'x{i}' for i in range(8))
    assert np.array_equal(s, np.arange(8.0)) and vel is None
    assert np.array_equal(eff.reshape(8, 6), L)


def test_a_reused_features_message_holds_exactly_the_last_fill():
    from sensor_msgs.msg import JointState
    out = JointState()
    L = np.arange(48.0).reshape(8, 6)
    a = features_to_msg([f'x{i}' for i in range(8)], np.arange(8.0), effort=L,
                        velocity=np.ones(8), out=out)
    assert a is out
    names = out.name
    # the same labels: the name list is kept; new values and matrix written
    features_to_msg(tuple(f'x{i}' for i in range(8)), np.arange(8.0) + 1, effort=L * 2, out=out)
    labels, s, vel, eff = msg_to_features(out)
    assert out.name is names and labels == tuple(f'x{i}' for i in range(8))
    assert np.array_equal(s, np.arange(8.0) + 1) and np.array_equal(eff, (L * 2).reshape(-1))
    assert vel is None                     # an absent velocity is emptied, not left stale
    # other labels, no matrix (a lost frame's NaNs): nothing of the previous fill remains
    features_to_msg(('a', 'b'), [np.nan, np.nan], out=out)
    labels, s, vel, eff = msg_to_features(out)
    assert labels == ('a', 'b') and np.isnan(s).all() and s.size == 2
    assert vel is None and eff is None
    # the result equals a fresh message's
    fresh = features_to_msg(('a', 'b'), [np.nan, np.nan])
    assert list(fresh.name) == list(out.name) and len(out.effort) == len(fresh.effort) == 0


def test_msg_to_pose_rejects_a_non_finite_position_and_other_types():
    from geometry_msgs.msg import PoseStamped
    msg = pose_to_msg(np.eye(4))
    msg.pose.position.y = float('nan')
    with pytest.raises(ValueError, match='position'):
        msg_to_pose(msg)
    with pytest.raises(ValueError, match='Pose'):
        msg_to_pose(PoseStamped().header)
