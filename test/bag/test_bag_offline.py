"""Bags written directly with rosbags (no DDS): ros2-bag-record layouts, plotting, bad input."""

import json
import shutil

import bag_run_messages as R
import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

from vs_ros.bag import topics as T
from vs_ros.bag.cdr import header_stamp_ns
from vs_ros.bag.plot import plot_bag, read_csv
from vs_ros.bag.reader import BagError, find_topic, iter_images, read_bag

TS = get_typestore(Stores.ROS2_JAZZY)
N = 12


def _header(i):
    sec, nsec = R.split(R.stamp_ns(i))
    return TS.types['std_msgs/msg/Header'](
        stamp=TS.types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nsec),
        frame_id='camera_optical')


def _twist(i):
    v, V = R.twist(i), TS.types['geometry_msgs/msg/Vector3']
    return TS.types['geometry_msgs/msg/Twist'](linear=V(*v[:3]), angular=V(*v[3:]))


def _joint(i, names, pos, vel=(), eff=()):
    return TS.types['sensor_msgs/msg/JointState'](
        header=_header(i), name=list(names), position=np.asarray(pos, float),
        velocity=np.asarray(vel, float), effort=np.asarray(eff, float))


def _image(i):
    return TS.types['sensor_msgs/msg/Image'](
        header=_header(i), height=R.IMAGE_H, width=R.IMAGE_W, encoding='mono8',
        is_bigendian=0, step=R.IMAGE_W, data=R.image(i).ravel())


def write_bag(path, storage=StoragePlugin.SQLITE3, ns='/robot1', version=8, images=False):
    """Write a bag shaped like ``ros2 bag record`` output: namespaced, plain Twist, no desired."""
    msgs = {f'{ns}/features': ('sensor_msgs/msg/JointState',
                               lambda i: _joint(i, R.LABELS, R.features(i),
                                                eff=R.interaction(i).ravel())),
            f'{ns}/measurements': ('sensor_msgs/msg/JointState',
                                   lambda i: _joint(i, R.MEAS_NAMES, *R.measurements(i))),
            f'{ns}/cmd_twist': ('geometry_msgs/msg/Twist', _twist),
            '/rosout_like': ('std_msgs/msg/String',
                             lambda i: TS.types['std_msgs/msg/String'](data=f'log {i}'))}
    if images:
        msgs[f'{ns}/camera/image_raw'] = ('sensor_msgs/msg/Image', _image)
    with Writer(path, version=version, storage_plugin=storage) as w:
        conns = {t: w.add_connection(t, typ, typestore=TS) for t, (typ, _) in msgs.items()}
        for i in range(N):
            for t, (typ, make) in msgs.items():
                w.write(conns[t], R.stamp_ns(i) + 1000, TS.serialize_cdr(make(i), typ))
    return path


@pytest.mark.parametrize('storage', [StoragePlugin.SQLITE3, StoragePlugin.MCAP])
def test_read_ros2_bag_record_layout(tmp_path, storage):
    path = write_bag(tmp_path / 'b', storage)
    data = read_bag(path)
    assert data.storage == storage.name.lower()
    assert data.features.topic == '/robot1/features'
    np.testing.assert_array_equal(data.features.s, [R.features(i) for i in range(N)])
    np.testing.assert_array_equal(data.features.stamp_ns, [R.stamp_ns(i) for i in range(N)])
    np.testing.assert_array_equal(data.features.t_ns, [R.stamp_ns(i) + 1000 for i in range(N)])
    assert not data.cmd.stamped
    np.testing.assert_array_equal(data.cmd.stamp_ns, data.cmd.t_ns)
    assert data.desired is None and data.pose is None and data.images is None
    assert data.topics['/rosout_like'].count == N
    assert data.target_points is None


def test_storage_file_paths(tmp_path):
    """The .mcap inside a bag, a bare .mcap, and an unfinalised directory all read."""
    path = write_bag(tmp_path / 'b', StoragePlugin.MCAP)
    inner = next(path.glob('*.mcap'))
    assert len(read_bag(inner).features) == N
    bare = tmp_path / 'loose' / 'x_0.mcap'
    bare.parent.mkdir()
    shutil.copy(inner, bare)
    assert len(read_bag(bare).features) == N
    assert len(read_bag(bare.parent).features) == N  # no metadata.yaml, one storage file


def test_plot_without_desired_or_images(tmp_path):
    path = write_bag(tmp_path / 'b')
    pngs = plot_bag(path, tmp_path / 'fig')
    # (cond(L) from the matrices the features messages carry)
    assert [p.stem for p in pngs] == ['feature_error', 'camera_velocity', 'condition_number',
                                      'image_trajectories']
    fe = read_csv(tmp_path / 'fig' / 'feature_error.csv')
    s = np.array([R.features(i) for i in range(N)])
    np.testing.assert_allclose(fe['e_x1'], s[:, 2] - s[-1, 2], atol=1e-15)  # s* = last
    assert fe['norm'][-1] == 0.0
    # no scenario, no controller count: the x axis is the header time
    np.testing.assert_allclose(fe['x'], (fe['stamp_ns'] - R.stamp_ns(0)) * 1e-9)
    vel = read_csv(tmp_path / 'fig' / 'camera_velocity.csv')
    np.testing.assert_array_equal(vel['stamp_ns'], [R.stamp_ns(i) + 1000 for i in range(N)])
    assert not (tmp_path / 'fig' / 'image_trajectories_desired.csv').exists()


def test_images_on_demand_and_namespace_choice(tmp_path):
    write_bag(tmp_path / 'b', StoragePlugin.MCAP, ns='/left', images=True)
    frames = list(iter_images(tmp_path / 'b'))
    assert [s for s, _ in frames] == [R.stamp_ns(i) for i in range(N)]
    np.testing.assert_array_equal(frames[5][1], R.image(5))
    names = ['/left/features', '/right/features', '/left/features/desired']
    with pytest.raises(BagError, match='several bag topics'):
        find_topic(names, 'features')
    assert find_topic(names, 'features', '/right') == '/right/features'
    assert find_topic(names, 'features/desired') == '/left/features/desired'
    assert find_topic(names, 'status') is None


def test_missing_and_malformed_paths(tmp_path):
    with pytest.raises(FileNotFoundError, match='no bag at'):
        read_bag(tmp_path / 'nothing')
    (tmp_path / 'empty').mkdir()
    with pytest.raises(BagError, match='no metadata.yaml'):
        read_bag(tmp_path / 'empty')
    (tmp_path / 'notes.txt').write_text('hello')
    with pytest.raises(BagError, match='neither a bag directory'):
        read_bag(tmp_path / 'notes.txt')
    bad = tmp_path / 'bad'
    bad.mkdir()
    (bad / 'metadata.yaml').write_text('rosbag2_bagfile_information: [unclosed')
    with pytest.raises(BagError, match='cannot read bag'):
        read_bag(bad)
    path = write_bag(tmp_path / 'trunc', StoragePlugin.MCAP)
    f = next(path.glob('*.mcap'))
    f.write_bytes(f.read_bytes()[:200])
    with pytest.raises(BagError):
        read_bag(path)
    path = write_bag(tmp_path / 'gone', StoragePlugin.SQLITE3)
    next(path.glob('*.db3')).unlink()
    with pytest.raises(BagError, match='missing'):
        read_bag(path)


def test_plot_needs_plottable_topics(tmp_path):
    with Writer(tmp_path / 'b', version=9) as w:
        c = w.add_connection('/chatter', 'std_msgs/msg/String', typestore=TS)
        w.write(c, 1, TS.serialize_cdr(TS.types['std_msgs/msg/String'](data='x'),
                                       'std_msgs/msg/String'))
    with pytest.raises(BagError, match='none of the plotted topics'):
        plot_bag(tmp_path / 'b', tmp_path / 'fig')


def test_bad_target_points_metadata(tmp_path):
    with Writer(tmp_path / 'b', version=9) as w:
        w.set_custom_data(T.TARGET_POINTS_KEY, json.dumps([[1, 2]]))
    with pytest.raises(BagError, match='x, y, z'):
        read_bag(tmp_path / 'b').target_points


def test_header_stamp_from_cdr():
    msg = _joint(3, ['a'], [1.0])
    raw = TS.serialize_cdr(msg, 'sensor_msgs/msg/JointState')
    assert header_stamp_ns(raw) == R.stamp_ns(3)
    big = TS.serialize_cdr(msg, 'sensor_msgs/msg/JointState', little_endian=False)
    assert header_stamp_ns(big) == R.stamp_ns(3)
    with pytest.raises(ValueError, match='too short'):
        header_stamp_ns(raw[:8])
    with pytest.raises(ValueError, match='encapsulation'):
        header_stamp_ns(b'\x12\x34' + raw[2:])


def test_topic_table_matches_runtime():
    runtime = pytest.importorskip('vs_ros.nodes.runtime')
    assert {runtime.TOPIC_IMAGE, runtime.TOPIC_CAMERA_INFO, runtime.TOPIC_POSE,
            runtime.TOPIC_MEASUREMENTS, runtime.TOPIC_FEATURES, runtime.TOPIC_DESIRED,
            runtime.TOPIC_CMD, runtime.TOPIC_STATUS, runtime.TOPIC_JOINT_STATES} == set(T.TOPICS)
    assert T.resolve('features', '/vs') == '/vs/features'
    assert T.resolve('features', '/') == '/features'
    assert T.resolve('/abs', '/vs') == '/abs'
    with pytest.raises(ValueError):
        T.resolve('a//b')


def test_argument_errors(tmp_path):
    record = pytest.importorskip('vs_ros.bag.record')
    replay = pytest.importorskip('vs_ros.bag.replay')
    with pytest.raises(ValueError, match='storage'):
        record.BagRecorder(None, tmp_path / 'x', storage='rosbag1')
    with pytest.raises(ValueError, match='timestamps'):
        record.BagRecorder(None, tmp_path / 'x', timestamps='wall')
    with pytest.raises(ValueError, match='rate'):
        replay.replay_bag(None, tmp_path, rate=0)
    with pytest.raises(ValueError, match='type name'):
        T.message_class('sensor_msgs/Image')
    write_bag(tmp_path / 'b')
    with pytest.raises(BagError, match='no camera/image_raw'):
        replay.replay_bag(None, tmp_path / 'b')
    assert record.record_main([str(tmp_path / 'b')]) == 2  # exists: refused before rclpy.init
    assert replay.replay_main([str(tmp_path / 'missing')]) == 2


def test_plot_draws_an_arm_s_joints_against_their_limits(tmp_path):
    """Check: joint_states of a Panda give joint_limits.png and the positions in its CSV."""
    from vs_ros.core.arm.models import panda
    arm = panda()
    names = arm.joint_names
    mid = (arm.q_min + arm.q_max) / 2

    def q(i):
        out = mid.copy()
        out[6] = mid[6] + (arm.q_max[6] - mid[6]) * i / (N - 1)     # joint 7 ends on its limit
        return out
    with Writer(tmp_path / 'arm', version=8, storage_plugin=StoragePlugin.SQLITE3) as w:
        c = w.add_connection('/robot1/joint_states', 'sensor_msgs/msg/JointState', typestore=TS)
        f = w.add_connection('/robot1/cmd_twist', 'geometry_msgs/msg/Twist', typestore=TS)
        for i in range(N):
            js = TS.serialize_cdr(_joint(i, names, q(i)), 'sensor_msgs/msg/JointState')
            w.write(c, R.stamp_ns(i) + 1000, js)
            tw = TS.serialize_cdr(_twist(i), 'geometry_msgs/msg/Twist')
            w.write(f, R.stamp_ns(i) + 1000, tw)
    pngs = plot_bag(tmp_path / 'arm', tmp_path / 'out')
    assert 'joint_limits.png' in [p.name for p in pngs]
    cols = read_csv(tmp_path / 'out' / 'joint_limits.csv')
    assert np.allclose(cols['panda_joint7'], [q(i)[6] for i in range(N)])
    assert np.isclose(cols['panda_joint7'][-1], arm.q_max[6])
