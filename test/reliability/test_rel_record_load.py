"""
Recording under load: the four nodes in lockstep (as fast as the loop runs) into a bag.

Counting method (at the source, independent of the recorder): the test node
subscribes every reliable topic with a ``(msg, MessageInfo)`` callback and
keeps each message's ``publication_sequence_number`` — the number the
*publisher* gave it (1, 2, 3 … per publisher).  After the run the nodes are
stopped first, then the recorder is closed (it drains what DDS delivered).
For every topic, with ``a`` and ``b`` the sequence numbers of the first and
the last message in the bag (matched by their CDR bytes):

* ``b`` = the last number the publisher used (nothing lost at the end);
* the bag holds exactly ``b − a + 1`` messages, all distinct (nothing lost or
  doubled between the first recorded message and the end).

Messages published before the recorder had discovered a publisher cannot be
in a volatile-durability bag; they are outside ``[a, b]`` and reported.
Images and camera_info (best-effort by design) are recorded and reported,
not asserted.  The period is 10 s (60 s with ``VS_ROS_RELIABILITY_FULL=1``).
"""

import hashlib
import threading
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile

from rel_support import config_with, FOUR, FULL, Nodes, record_case, wait_until

from vs_ros.bag.reader import open_reader
from vs_ros.bag.record import BagRecorder
from vs_ros.bag.topics import message_class, TOPICS

pytestmark = pytest.mark.dds

PERIOD = 60.0 if FULL else 10.0
RELIABLE_TOPICS = ('camera/pose', 'measurements', 'features', 'features/desired', 'cmd_twist',
                   'status')


def test_bag_counts_equal_published_counts_at_full_rate(tmp_path):
    from vs_ros.ros.qos import LATCHED, RELIABLE
    cfg = config_with(tmp_path)
    ctx = rclpy.context.Context()
    rclpy.init(args=[], context=ctx)
    node = rclpy.create_node('rel_recorder', context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    seqs = {t: {} for t in RELIABLE_TOPICS}      # topic → {sha1(cdr): publication seq}
    lock = threading.Lock()

    def counter(topic):
        def cb(data, info):
            with lock:
                seqs[topic][hashlib.sha1(data).digest()] = info['publication_sequence_number']
        return cb
    for t in RELIABLE_TOPICS:
        cls = message_class(TOPICS[t].msgtype) if TOPICS[t].msgtype else \
            message_class('geometry_msgs/msg/TwistStamped')
        qos = LATCHED if t.endswith('desired') else QoSProfile(
            history=RELIABLE.history, depth=1000, reliability=RELIABLE.reliability)
        node.create_subscription(cls, t, counter(t), qos, raw=True)
    bag = tmp_path / 'load_bag'
    recorder = BagRecorder(node, bag, depth=1000)
    running = [True]

    def spin():
        while running[0] and ctx.ok():
            executor.spin_once(timeout_sec=0.05)
    th = threading.Thread(target=spin, daemon=True)
    th.start()
    nodes = Nodes(cfg, tmp_path)
    try:
        nodes.up(*FOUR)
        assert wait_until(lambda: all(seqs[t] for t in RELIABLE_TOPICS), 60.0), \
            {t: len(v) for t, v in seqs.items()}
        t0 = time.monotonic()
        time.sleep(PERIOD)          # the load period itself (not a synchronisation)
        elapsed = time.monotonic() - t0
        for n in ('sim_robot', 'feature_extractor', 'spherical_features', 'controller'):
            nodes.stop(n)            # upstream first: every message has its answer
        counts = recorder.close()    # drains what DDS delivered, writes the queue
    finally:
        nodes.stop_all()
        running[0] = False
        th.join(5.0)
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    in_bag = {t: [] for t in TOPICS}
    with open_reader(bag) as reader:
        for conn, _, raw in reader.messages():
            in_bag[conn.topic.lstrip('/')].append(hashlib.sha1(bytes(raw)).digest())
    rows, problems = [], []
    for t in RELIABLE_TOPICS:
        published = seqs[t]
        got = [published.get(h) for h in in_bag[t]]
        unknown = sum(g is None for g in got)
        known = sorted(g for g in got if g is not None)
        last = max(published.values())
        a, b = known[0], known[-1]
        ok = (unknown == 0 and b == last and len(in_bag[t]) == b - a + 1
              and len(set(in_bag[t])) == len(in_bag[t]))
        if not ok:
            problems.append((t, unknown, a, b, last, len(in_bag[t])))
        rows.append(f'{t} {len(in_bag[t])}/{b - a + 1}')
    rate = len(in_bag['features']) / elapsed
    best_effort = {t: counts.get('/' + t, 0) for t in ('camera/image_raw', 'camera/camera_info')}
    assert not problems, problems
    record_case(f'recording under load ({PERIOD:g} s, lockstep at full rate, '
                'BagRecorder depth 1000)',
                'bag count = published count (publisher sequence numbers) on every reliable topic',
                f'{rate:.0f} iterations/s; in bag / published: {", ".join(rows)}; best effort: '
                f'images {best_effort["camera/image_raw"]}, camera_info '
                f'{best_effort["camera/camera_info"]}')
