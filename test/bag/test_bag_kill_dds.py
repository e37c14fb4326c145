"""SIGKILL of a recording over DDS: ``vs-ros record`` and ``vs-ros run --record`` (issue 17)."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time

import bag_rclpy_messages as M
import bag_run_messages as R
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image, JointState

from vs_ros.bag.plot import plot_bag, read_csv
from vs_ros.bag.reader import BagError, read_bag
from vs_ros.bag.replay import replay_bag
from vs_ros.ros.qos import RELIABLE, SENSOR

pytestmark = pytest.mark.dds

REPO = Path(__file__).resolve().parents[2]
TIMEOUT = 30.0
FLUSH = 0.25     # the recorder's --flush-period here


def _env():
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(REPO)] + ([env['PYTHONPATH']]
                                                       if env.get('PYTHONPATH') else []))
    return env


def wait_until(pred, timeout=TIMEOUT, what='condition', poll=0.005):
    """Poll ``pred`` until true; fail with ``what`` after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > deadline:
            raise AssertionError(f'timed out waiting for {what}')
        time.sleep(poll)


def _live_counts(bag: Path) -> tuple[int, int, int]:
    """(features, pose, cmd) messages an unfinished bag holds now (0 while none is flushed)."""
    try:
        data = read_bag(bag, images=False)
    except (BagError, FileNotFoundError):
        return 0, 0, 0
    return tuple(0 if s is None else len(s) for s in (data.features, data.pose, data.cmd))


def _live_features(bag: Path) -> int:
    """Features messages an unfinished bag holds right now (0 while nothing is flushed)."""
    return _live_counts(bag)[0]


@pytest.fixture(scope='module')
def ros():
    rclpy.init()
    executor = SingleThreadedExecutor()
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    yield executor
    executor.shutdown(timeout_sec=5.0)
    thread.join(timeout=5.0)
    rclpy.try_shutdown()


RELIABLE_TOPICS = {'features': (JointState, M.features), 'camera/pose': (M.PoseStamped, M.pose),
                   'cmd_twist': (M.TwistStamped, M.twist_stamped),
                   'status': (M.DiagnosticArray, M.status)}


def _killed_record(tmp_path, ros):
    """
    Record with ``vs-ros record``, SIGKILL it mid-run; return (bag, publish times, t_kill).

    The kill comes 40 iterations (and at least 1.2 s) after the live bag was seen
    to hold 30 flushed features messages, while publishing goes on at ~60
    iterations/s.  (Fast
    DDS acknowledges reliable samples with its 3 s heartbeat, too slow to
    time each iteration by ``wait_for_all_acked``: the times are publish
    times; delivery to the recorder process takes milliseconds here.)
    """
    bag = tmp_path / 'killed'
    proc = subprocess.Popen([sys.executable, '-m', 'vs_ros.cli', 'record', str(bag),
                             '--flush-period', str(FLUSH), '--ros-args', '-r', '__ns:=/kill'],
                            env=_env(), stderr=subprocess.PIPE, text=True)
    pub_node = Node('bag_kill_pub', namespace='/kill')
    acked: list[int] = []
    try:
        pubs = {rel: pub_node.create_publisher(t, rel, RELIABLE)
                for rel, (t, _) in RELIABLE_TOPICS.items()}
        img = pub_node.create_publisher(Image, 'camera/image_raw', SENSOR)
        info = pub_node.create_publisher(CameraInfo, 'camera/camera_info', SENSOR)
        everyone = list(pubs.values()) + [img, info]
        wait_until(lambda: all(p.get_subscription_count() >= 1 for p in everyone)
                   or proc.poll() is not None, what='the recorder subscriptions')
        assert proc.poll() is None, proc.stderr.read()
        i, extra, t_seen = 0, None, None
        # go on for 40 iterations and at least 1.2 s after the live bag held 30 features, so
        # that those 30 are older than 1 s at the kill
        while extra is None or i < extra or time.monotonic() - t_seen < 1.2:
            img.publish(M.image(i))
            info.publish(M.camera_info(i))
            for rel, (_, make) in RELIABLE_TOPICS.items():
                pubs[rel].publish(make(i))
            acked.append(time.monotonic_ns())
            i += 1
            if extra is None and i % 10 == 0 and _live_features(bag) >= 30:
                extra = i + 40          # readable while recording: now keep going, then kill
                t_seen = time.monotonic()
            assert i < 5000, 'the live bag never showed 30 flushed features messages'
            time.sleep(0.01)            # ~60 iterations/s
        t_kill = time.monotonic_ns()
        proc.send_signal(signal.SIGKILL)
        proc.wait(TIMEOUT)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        pub_node.destroy_node()
    assert proc.returncode == -signal.SIGKILL
    return bag, np.array(acked), t_kill


@pytest.fixture(scope='module')
def killed(ros, tmp_path_factory):
    return _killed_record(tmp_path_factory.mktemp('kill'), ros)


def test_sigkill_loses_at_most_the_last_second(killed):
    bag, acked, t_kill = killed
    assert not (bag / 'metadata.yaml').exists()
    data = read_bag(bag)
    assert data.salvage is not None and 'not finalised' in data.recovery
    # every iteration published more than 1 s before the kill is in the bag, for every
    # reliable topic, with no gap
    must = int(np.sum(acked < t_kill - 1_000_000_000))
    assert must >= 30
    print(f'published {len(acked)} iterations, {must} more than 1 s before the kill; bag holds '
          f'{len(data.features)} features: lost the last '
          f'{(t_kill - acked[len(data.features) - 1]) * 1e-9:.3f} s')
    for series, expect in ((data.features, lambda i: R.stamp_ns(i)),
                           (data.cmd, lambda i: R.stamp_ns(i)),
                           (data.pose, lambda i: R.stamp_ns(i)),
                           (data.status, lambda i: R.stamp_ns(i))):
        n = len(series)
        assert must <= n <= len(acked), series.topic
        np.testing.assert_array_equal(series.stamp_ns, [expect(i) for i in range(n)])
    n = len(data.features)
    np.testing.assert_array_equal(data.features.s, [R.features(i) for i in range(n)])
    np.testing.assert_array_equal(data.features.L, [R.interaction(i) for i in range(n)])
    # best-effort images: no acknowledgement, but what is there decodes and is in order
    assert len(data.images) > 0 and np.all(np.diff(data.images.stamp_ns) > 0)
    k = int(round((data.images.stamp_ns[-1] - R.BASE_STAMP) / R.PERIOD_NS))
    np.testing.assert_array_equal(data.images.last, R.image(k))


def test_killed_bag_plots_and_says_so(killed, tmp_path, capsys):
    from vs_ros.cli import main
    bag = killed[0]
    assert main(['plot', str(bag), '--out', str(tmp_path)]) == 0
    out = capsys.readouterr()
    assert 'not finalised' in out.err and 'salvaged' in out.err
    n = len(read_bag(bag, images=False).features)
    assert len(read_csv(tmp_path / 'feature_error.csv')['stamp_ns']) == n
    assert (tmp_path / 'camera_path.png').stat().st_size > 5000


def test_killed_bag_replays(killed, ros):
    bag = killed[0]
    n_img = len(read_bag(bag, images=False).images)
    sub_node = Node('bag_kill_replay_sub', namespace='/kill_again')
    got = []
    sub_node.create_subscription(Image, 'camera/image_raw', got.append,
                                 QoSProfile(depth=2000,
                                            reliability=ReliabilityPolicy.BEST_EFFORT))
    ros.add_node(sub_node)
    said = []
    node = Node('bag_kill_replay', namespace='/kill_again')
    try:
        counts = replay_bag(node, bag, ['camera/image_raw'], rate=float('inf'),
                            wait_for_subscribers=1,
                            timeout=TIMEOUT, on_salvage=said.append)
        assert counts['camera/image_raw'] == n_img
        assert len(said) == 1 and 'salvaged' in said[0]
        wait_until(lambda: len(got) >= n_img * 0.9, what='replayed frames')
    finally:
        node.destroy_node()
        ros.remove_node(sub_node)
        sub_node.destroy_node()


def _children(pid: int) -> list[int]:
    kids = []
    for task in Path(f'/proc/{pid}/task').iterdir():
        try:
            kids += [int(c) for c in (task / 'children').read_text().split()]
        except OSError:
            pass
    return kids


def test_sigkill_of_vs_ros_run_record(tmp_path):
    """The whole launcher (recorder inside) is SIGKILLed mid-servo: the run still plots."""
    cfg = tmp_path / 'slow.yaml'
    text = (REPO / 'config' / 'four_points_45deg.yaml').read_text()
    assert 'lambda: 0.2\n' in text
    cfg.write_text(text.replace('lambda: 0.2\n', 'lambda: 0.01\n'))   # ~1000 iterations
    bag = tmp_path / 'run'
    proc = subprocess.Popen([sys.executable, '-m', 'vs_ros.cli', 'run', str(cfg), '--quiet',
                             '--timeout', '300', '--record', str(bag)], env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    nodes = []
    try:
        wait_until(lambda: min(np.subtract(_live_counts(bag), (15, 10, 10))) >= 0
                   or proc.poll() is not None,
                   timeout=120.0, what='15 features, 10 poses, 10 commands on disk', poll=0.2)
        assert proc.poll() is None, proc.stderr.read()
        nodes = _children(proc.pid)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(TIMEOUT)
    finally:
        for pid in nodes:          # the nodes run in their own sessions
            try:
                os.killpg(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        for pid in nodes:
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass
    data = read_bag(bag)
    assert data.recovery is not None and 'salvaged' in data.recovery
    assert len(data.features) >= 15 and len(data.pose) >= 10 and len(data.cmd) >= 10
    assert data.images is not None and data.images.first is not None
    assert np.all(np.diff(data.features.stamp_ns) > 0)
    pngs = plot_bag(bag, tmp_path / 'plots')
    assert {p.stem for p in pngs} >= {'feature_error', 'camera_velocity', 'camera_path'}
    path = read_csv(tmp_path / 'plots' / 'camera_path.csv')
    np.testing.assert_array_equal(path['pz'], data.pose.position[:len(path['pz']), 2])
