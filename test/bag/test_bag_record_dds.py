"""Record a known run over DDS, read it back (rosbags, mcap, read_bag), plot it and replay it."""

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time
import warnings

import bag_rclpy_messages as M
import bag_run_messages as R
import numpy as np
import pytest
import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image, JointState

from vs_ros.bag.plot import plot_bag, read_csv
from vs_ros.bag.reader import open_reader, read_bag
from vs_ros.bag.record import BagRecorder
from vs_ros.bag.replay import replay_bag
from vs_ros.bag.topics import TARGET_POINTS_KEY
from vs_ros.ros.qos import LATCHED, RELIABLE, SENSOR

pytestmark = pytest.mark.dds

N = 30
NS = '/vs'
TIMEOUT = 20.0
REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / 'test' / 'nodes'))

import dds_probe  # noqa: E402, I100


def wait_until(pred, timeout=TIMEOUT, what='condition'):
    """Poll ``pred`` until true; fail with ``what`` after ``timeout`` s (the shared helper)."""
    return dds_probe.wait_until(pred, timeout, what)


class Spinner:
    """An executor spinning in a background thread; nodes can be added while it runs."""

    def __init__(self):
        """Start spinning."""
        self.executor = SingleThreadedExecutor()
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def add(self, node):
        """Add ``node`` to the running executor."""
        self.executor.add_node(node)
        return node

    def stop(self):
        """Shut the executor down."""
        self.executor.shutdown(timeout_sec=5.0)
        self.thread.join(timeout=5.0)


@pytest.fixture(scope='module')
def ros():
    rclpy.init()
    spinner = Spinner()
    yield spinner
    spinner.stop()
    rclpy.try_shutdown()


MAKERS = {  # relative topic → (type, QoS, message of iteration i)
    'camera/image_raw': (Image, SENSOR, M.image),
    'camera/camera_info': (CameraInfo, SENSOR, M.camera_info),
    'camera/pose': (M.PoseStamped, RELIABLE, M.pose),
    'measurements': (JointState, RELIABLE, M.measurements),
    'features': (JointState, RELIABLE, M.features),
    'cmd_twist': (M.TwistStamped, RELIABLE, M.twist_stamped),
    'status': (M.DiagnosticArray, RELIABLE, M.status),
    'joint_states': (JointState, RELIABLE, M.joint_states),
}


@pytest.fixture(scope='module')
def run(ros, tmp_path_factory):
    """Publish N iterations of every topic (+1 latched desired) into a recorded MCAP bag."""
    path = tmp_path_factory.mktemp('rec') / 'run'
    pub_node = Node('bag_test_pub', namespace=NS)
    rec_node = ros.add(Node('bag_test_rec', namespace=NS))
    desired_pub = pub_node.create_publisher(JointState, 'features/desired', LATCHED)
    desired_pub.publish(M.desired())  # before the recorder exists: transient local
    recorder = BagRecorder(rec_node, path,
                           metadata={TARGET_POINTS_KEY: json.dumps(R.TARGET)})
    pubs = {rel: pub_node.create_publisher(t, rel, q) for rel, (t, q, _) in MAKERS.items()}
    wait_until(lambda: all(p.get_subscription_count() >= 1 for p in pubs.values()),
               what='recorder subscriptions')
    wait_until(lambda: recorder.counts().get(f'{NS}/features/desired') == 1,
               what='latched desired features')
    hashes = {f'{NS}/{rel}': str(pub_node.get_publishers_info_by_topic(f'{NS}/{rel}')[0]
              .topic_type_hash) for rel in MAKERS}
    for i in range(N):
        for rel, (_, _, make) in MAKERS.items():
            pubs[rel].publish(make(i))
        # lockstep: this test checks content and counts, test_nominal_rate checks throughput
        wait_until(lambda: all(v >= i + 1 for k, v in recorder.received().items()
                               if not k.endswith('/desired')), what=f'iteration {i} received')
    counts = recorder.close()
    ros.executor.remove_node(rec_node)
    rec_node.destroy_node()
    pub_node.destroy_node()
    return path, counts, hashes


def test_counts_match_published(run):
    path, counts, _ = run
    expected = {f'{NS}/{rel}': N for rel in MAKERS} | {f'{NS}/features/desired': 1}
    assert counts == expected
    seen: dict[str, int] = {}
    with open_reader(path) as reader:
        for conn, _t, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)  # every message decodes
            seen[conn.topic] = seen.get(conn.topic, 0) + 1
        assert {c.topic: c.msgcount for c in reader.connections} == expected
    assert seen == expected
    assert (path / 'metadata.yaml').is_file()


def test_bag_is_self_describing(run):
    path, _, hashes = run
    with open_reader(path) as reader:
        for conn in reader.connections:
            assert conn.msgdef.data.strip(), conn.topic
            if conn.topic in hashes:
                assert conn.digest == hashes[conn.topic], conn.topic
        qos = {c.topic: c.ext.offered_qos_profiles[0] for c in reader.connections}
    assert qos[f'{NS}/features/desired'].durability.name == 'TRANSIENT_LOCAL'
    assert qos[f'{NS}/camera/image_raw'].reliability.name == 'BEST_EFFORT'
    assert qos[f'{NS}/features'].reliability.name == 'RELIABLE'


def test_mcap_library_decodes(run):
    mcap_reader = pytest.importorskip('mcap_ros2.reader')
    path, counts, _ = run
    files = list(path.glob('*.mcap'))
    assert len(files) == 1
    seen: dict[str, int] = {}
    feats = []
    for m in mcap_reader.read_ros2_messages(str(files[0])):
        seen[m.channel.topic] = seen.get(m.channel.topic, 0) + 1
        if m.channel.topic == f'{NS}/features':
            feats.append(list(m.ros_msg.position))
    assert seen == counts
    np.testing.assert_array_equal(np.array(feats), np.array([R.features(i) for i in range(N)]))


def test_read_bag_values(run):
    path = run[0]
    data = read_bag(path)
    assert data.storage == 'mcap'
    stamps = np.array([R.stamp_ns(i) for i in range(N)], dtype=np.int64)
    f = data.features
    assert f.labels == R.LABELS
    np.testing.assert_array_equal(f.stamp_ns, stamps)
    np.testing.assert_array_equal(f.s, [R.features(i) for i in range(N)])
    np.testing.assert_array_equal(f.L, [R.interaction(i) for i in range(N)])
    np.testing.assert_array_equal(data.desired.s, [R.DESIRED])
    m = data.measurements
    assert m.ids == ('p0', 'p1', 'p2', 'p3') and m.names == R.MEAS_NAMES
    exp = np.array([R.measurements(i)[0] for i in range(N)])
    np.testing.assert_array_equal(m.values, exp)
    np.testing.assert_array_equal(m.uv[:, 1], exp[:, 2:4])
    np.testing.assert_array_equal(m.valid[:, 3], [i % 10 != 5 for i in range(N)])
    assert m.valid[:, :3].all()
    np.testing.assert_array_equal(data.cmd.twist, [R.twist(i) for i in range(N)])
    assert data.cmd.stamped
    np.testing.assert_array_equal(data.pose.position, [R.pose(i)[0] for i in range(N)])
    np.testing.assert_array_equal(data.pose.quaternion, [R.pose(i)[1] for i in range(N)])
    assert data.pose.frame_id == 'target'
    T = data.pose.matrices()
    a = 0.01 * (N - 1)
    np.testing.assert_allclose(T[-1, :2, :2], [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]],
                               atol=1e-12)
    assert data.status.values == [R.status_values(i) for i in range(N)]
    np.testing.assert_array_equal(data.status.numeric('condition_number'),
                                  [10.0 + 0.5 * i for i in range(N)])
    np.testing.assert_array_equal(data.camera_info.K, R.K)
    assert tuple(data.joints.names) == M.JOINT_NAMES
    np.testing.assert_array_equal(data.joints.position, [M.joint_positions(i) for i in range(N)])
    np.testing.assert_array_equal(data.images.stamp_ns, stamps)
    np.testing.assert_array_equal(data.images.first, R.image(0))
    np.testing.assert_array_equal(data.images.last, R.image(N - 1))
    np.testing.assert_array_equal(data.target_points, R.TARGET)
    # receive times: monotonic, and after the publication stamps are irrelevant (synthetic)
    assert np.all(np.diff(f.t_ns) >= 0)


def test_plot_csv_matches_bag(run, tmp_path):
    path = run[0]
    pngs = plot_bag(path, tmp_path)
    names = [p.stem for p in pngs]
    assert names == ['feature_error', 'camera_velocity', 'condition_number',
                     'image_trajectories', 'camera_path']
    for p in pngs:
        assert p.stat().st_size > 5000 and p.read_bytes()[:4] == b'\x89PNG'
    stamps = np.array([R.stamp_ns(i) for i in range(N)], dtype=np.int64)
    fe = read_csv(tmp_path / 'feature_error.csv')
    np.testing.assert_array_equal(fe['stamp_ns'], stamps)
    np.testing.assert_allclose(fe['t'], (stamps - stamps[0]) * 1e-9)
    err = np.array([R.features(i) - R.DESIRED for i in range(N)])
    for j, lb in enumerate(R.LABELS):
        np.testing.assert_allclose(fe[f'e_{lb}'], err[:, j], rtol=0, atol=1e-15)
    np.testing.assert_allclose(fe['norm'], np.linalg.norm(err, axis=1), atol=1e-15)
    vel = read_csv(tmp_path / 'camera_velocity.csv')
    np.testing.assert_array_equal(np.column_stack([vel[k] for k in
                                                   ('vx', 'vy', 'vz', 'wx', 'wy', 'wz')]),
                                  [R.twist(i) for i in range(N)])
    tr = read_csv(tmp_path / 'image_trajectories.csv')
    exp = np.array([R.measurements(i)[0] for i in range(N)])
    np.testing.assert_array_equal(tr['p3.u'], exp[:, 6])  # NaN where lost survives CSV
    des = read_csv(tmp_path / 'image_trajectories_desired.csv')
    np.testing.assert_allclose(des['u'], R.K[0, 0] * R.DESIRED[0::2] + R.K[0, 2])
    np.testing.assert_allclose(des['v'], R.K[1, 1] * R.DESIRED[1::2] + R.K[1, 2])
    cp = read_csv(tmp_path / 'camera_path.csv')
    np.testing.assert_array_equal(cp['pz'], [R.pose(i)[0][2] for i in range(N)])
    # no scenario in this bag: realtime, the x axis is the header time
    np.testing.assert_allclose(fe['x'], fe['t'])
    frames = read_csv(tmp_path / 'camera_path_frames.csv')
    assert frames['pose_index'][0] == 0 and frames['pose_index'][-1] == N - 1
    np.testing.assert_array_equal(frames['z'][[0, -1]], [R.pose(0)[0][2], R.pose(N - 1)[0][2]])
    np.testing.assert_array_equal(read_csv(tmp_path / 'camera_path_target.csv')['x'],
                                  [p[0] for p in R.TARGET])
    cn = read_csv(tmp_path / 'condition_number_status.csv')
    np.testing.assert_array_equal(cn['condition_number'], [10.0 + 0.5 * i for i in range(N)])
    cl = read_csv(tmp_path / 'condition_number.csv')
    np.testing.assert_allclose(cl['cond_L'], [np.linalg.cond(R.interaction(i)) for i in range(N)])


def test_replay_same_stamps_and_count(run, ros):
    path = run[0]
    sub_node = ros.add(Node('bag_test_replay_sub', namespace='/again'))
    got = {'img': [], 'info': []}
    deep = QoSProfile(depth=200, reliability=ReliabilityPolicy.BEST_EFFORT)
    sub_node.create_subscription(Image, 'camera/image_raw', got['img'].append, deep)
    sub_node.create_subscription(CameraInfo, 'camera/camera_info', got['info'].append, deep)
    replay_node = Node('bag_test_replay', namespace='/again')
    try:
        counts = replay_bag(replay_node, path, rate=1.0, wait_for_subscribers=1,
                            timeout=TIMEOUT)
        assert counts == {'camera/image_raw': N, 'camera/camera_info': N}
        wait_until(lambda: len(got['img']) == N and len(got['info']) == N, what='replayed')
    finally:
        replay_node.destroy_node()
        ros.executor.remove_node(sub_node)
        sub_node.destroy_node()
    stamps = [R.split(R.stamp_ns(i)) for i in range(N)]
    assert [(m.header.stamp.sec, m.header.stamp.nanosec) for m in got['img']] == stamps
    assert [(m.header.stamp.sec, m.header.stamp.nanosec) for m in got['info']] == stamps
    assert bytes(got['img'][7].data) == R.image(7).tobytes()


def test_sqlite_unstamped_twist_header_times(ros, tmp_path):
    """Plain Twist found through the graph, sqlite3 storage, bag time = header stamps."""
    path = tmp_path / 'twist'
    pub_node = Node('bag_test_pub2', namespace='/robot2')
    rec_node = ros.add(Node('bag_test_rec2', namespace='/robot2'))
    recorder = BagRecorder(rec_node, path, ['cmd_twist', 'features'], storage='sqlite3',
                           timestamps='header')
    assert recorder.pending == ['/robot2/cmd_twist']
    cmd = pub_node.create_publisher(M.Twist, 'cmd_twist', RELIABLE)
    feat = pub_node.create_publisher(JointState, 'features', RELIABLE)
    wait_until(lambda: cmd.get_subscription_count() >= 1 and feat.get_subscription_count() >= 1,
               what='subscriptions')
    n = 5
    for i in range(n):
        cmd.publish(M.twist(i))
        feat.publish(M.features(i))
    for p in (cmd, feat):
        assert p.wait_for_all_acked(Duration(seconds=TIMEOUT))
    wait_until(lambda: recorder.received() == {'/robot2/features': n, '/robot2/cmd_twist': n},
               what='messages')
    recorder.close()
    ros.executor.remove_node(rec_node)
    rec_node.destroy_node()
    pub_node.destroy_node()
    data = read_bag(path, namespace='/robot2')
    assert data.storage == 'sqlite3'
    assert data.topics['/robot2/cmd_twist'].msgtype == 'geometry_msgs/msg/Twist'
    assert not data.cmd.stamped
    np.testing.assert_array_equal(data.cmd.twist, [R.twist(i) for i in range(n)])
    np.testing.assert_array_equal(data.features.t_ns, [R.stamp_ns(i) for i in range(n)])
    assert data.cmd.t_ns.min() > R.stamp_ns(n)  # Twist has no header: receive time


def test_nominal_rate_no_loss(ros, tmp_path):
    """640×480 mono8 at 30 Hz plus every JointState/twist/status topic: nothing lost."""
    path = tmp_path / 'rate'
    pub_node = Node('bag_test_pub3', namespace='/rate')
    rec_node = ros.add(Node('bag_test_rec3', namespace='/rate'))
    recorder = BagRecorder(rec_node, path)
    pubs = {rel: pub_node.create_publisher(t, rel, q) for rel, (t, q, _) in MAKERS.items()
            if rel != 'camera/image_raw'}
    img_pub = pub_node.create_publisher(Image, 'camera/image_raw', SENSOR)
    wait_until(lambda: all(p.get_subscription_count() >= 1
                           for p in list(pubs.values()) + [img_pub]), what='subscriptions')
    big = Image(height=480, width=640, encoding='mono8', step=640,
                data=np.random.default_rng(0).integers(0, 255, 640 * 480, np.uint8).tobytes())
    n, period = 45, 1.0 / 30.0
    start = time.monotonic()
    for i in range(n):
        big.header = M.header(i)
        img_pub.publish(big)
        for rel, p in pubs.items():
            p.publish(MAKERS[rel][2](i))
        time.sleep(max(0.0, start + (i + 1) * period - time.monotonic()))
    expected = {f'/rate/{rel}': n for rel in MAKERS} | {'/rate/features/desired': 0}
    try:
        wait_until(lambda: recorder.received() == expected, what=f'{n} messages per topic')
    except AssertionError as exc:
        raise AssertionError(f'{exc}: got {recorder.received()}') from None
    assert recorder.close() == expected
    ros.executor.remove_node(rec_node)
    rec_node.destroy_node()
    pub_node.destroy_node()
    data = read_bag(path)
    np.testing.assert_array_equal(data.images.stamp_ns, [R.stamp_ns(i) for i in range(n)])
    assert data.images.last.shape == (480, 640)


def test_record_main_finalises_on_sigint(ros, tmp_path):
    path = tmp_path / 'cli'
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(REPO)] + ([env['PYTHONPATH']]
                                                       if env.get('PYTHONPATH') else []))
    code = 'import sys; from vs_ros.bag.record import record_main; ' \
           'sys.exit(record_main(sys.argv[1:]))'
    proc = subprocess.Popen([sys.executable, '-c', code, str(path), '--topics', 'features',
                             '--target-points', json.dumps(R.TARGET),
                             '--ros-args', '-r', '__ns:=/cli'],
                            env=env, stderr=subprocess.PIPE, text=True)
    pub_node = Node('bag_test_pub4', namespace='/cli')
    try:
        pub = pub_node.create_publisher(JointState, 'features', RELIABLE)
        wait_until(lambda: pub.get_subscription_count() >= 1 or proc.poll() is not None,
                   what='the record process subscription')
        assert proc.poll() is None, proc.stderr.read()
        for i in range(5):
            pub.publish(M.features(i))
        assert pub.wait_for_all_acked(Duration(seconds=TIMEOUT))
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=TIMEOUT)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        pub_node.destroy_node()
    assert proc.returncode == 0, err
    assert 'wrote' in err
    data = read_bag(path)
    np.testing.assert_array_equal(data.features.s, [R.features(i) for i in range(5)])
    np.testing.assert_array_equal(data.target_points, R.TARGET)


def test_record_main_finalises_a_bag_interrupted_during_its_set_up(tmp_path):
    """A Ctrl-C while the recorder is being built (bag open, not yet spinning) still finalises."""
    path = tmp_path / 'early'
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(REPO)] + ([env['PYTHONPATH']]
                                                       if env.get('PYTHONPATH') else []))
    # the interrupt arrives inside BagRecorder's constructor, right after the bag is opened:
    # the window in which the soak's SIGINT once landed
    code = '\n'.join([
        'import os, signal, sys',
        'from vs_ros.bag import record',
        'class Early(record.BagRecorder):',
        '    def __init__(self, *a, **k):',
        '        super().__init__(*a, **k)',
        '        os.kill(os.getpid(), signal.SIGINT)',
        'record.BagRecorder = Early',
        'sys.exit(record.record_main(sys.argv[1:]))'])
    proc = subprocess.run([sys.executable, '-c', code, str(path), '--topics', 'features'],
                          env=env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert 'wrote' in proc.stderr and 'features 0' in proc.stderr, proc.stderr
    with warnings.catch_warnings():
        warnings.simplefilter('error')      # an unfinalised bag is salvaged with a warning
        read_bag(path)
