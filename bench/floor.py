"""
Floors of the end-to-end loop, measured in the same run as the loop (issue 18).

Two kinds, both with the nodes' own code, executor and Fast DDS profile:

* **hops** (:func:`measure_hops`): one DDS hop of each message the loop sends —
  the image (``sensor_msgs/Image`` mono8 at the row's size, sensor-data QoS),
  the measurements and the features (``JointState`` as the nodes build them,
  reliable) and the twist (``TwistStamped``) — from a sender process to a
  receiver process that spins :func:`vs_ros.nodes.runtime.make_executor` with
  :func:`~vs_ros.nodes.runtime.spin`, as the nodes do.  Latency = reception −
  ``header.stamp`` set just before ``publish``, the same definition as the
  loop's.  The four messages are sent once per period, a quarter period
  apart, at the row's rate.  The receiver's CPU per message taken (its whole
  process: executor, Fast DDS threads, conversion) and the sender's per message
  sent are the **transport** part of a node's CPU floor.
* **core work** (:func:`measure_work`): what each node computes per frame, in
  this process, from the row's scenario file: the render, the extraction,
  the features, the control step, the message conversions, and the
  (de)serialisation of every message the node takes or sends (a send:
  ``publish()`` on a publisher without subscribers, in a private context,
  inside the network namespace — ``rclpy.serialization.serialize_message``
  outside it; a take: ``deserialize_message``, the C code path of the
  executor's take).

The loop's latency floor is ``hop(image) + extraction + hop(measurements) +
features + hop(features) + control + hop(twist)`` (medians; :func:`latency_floor_spread`
gives its percentiles with each part's own spread); a node's CPU floor
per frame is its core work plus the (de)serialisation of its messages, and, as a
second floor, plus the transport CPU of each message it takes and sends.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import subprocess
import sys
import time

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

# the node processes' thread limits (vs_ros/nodes/__init__.py), before numpy and cv2 load
import vs_ros.nodes  # noqa: E402, F401, I100, I202

import numpy as np  # noqa: E402, I100

HOP_TOPICS = ('image', 'measurements', 'features', 'twist')


# ------------------------------------------------------------------ hops
def _messages(width: int, height: int, n_points: int = 4):
    """Return one message of each kind, built as the nodes build them."""
    from vs_ros.ros.conversions import features_to_msg, numpy_to_image, twist_to_msg
    img = numpy_to_image(np.full((height, width), 20, np.uint8), 'mono8')
    img.header.frame_id = 'camera_optical_frame'
    labels = tuple(f'p{i}.{c}' for i in range(n_points) for c in 'uv')
    meas = features_to_msg(labels, np.linspace(100, 400, 2 * n_points),
                           velocity=np.ones(2 * n_points))
    flabels = tuple(f'{c}{i}' for i in range(n_points) for c in 'xy')
    feat = features_to_msg(flabels, np.linspace(-0.2, 0.2, 2 * n_points),
                           effort=np.linspace(-1, 1, 12 * n_points))
    tw = twist_to_msg(np.array([0.01, -0.02, 0.03, 0.001, -0.002, 0.003]), stamped=True)
    tw.header.frame_id = 'camera_optical_frame'
    return {'image': img, 'measurements': meas, 'features': feat, 'twist': tw}


def _qos_pairs():
    """Return (publisher QoS, subscription QoS) of each hop, as in the loop."""
    from vs_ros.ros.qos import LATEST, LATEST_SENSOR, RELIABLE_OUT, SENSOR
    return {'image': (SENSOR, LATEST_SENSOR), 'measurements': (RELIABLE_OUT, LATEST),
            'features': (RELIABLE_OUT, LATEST), 'twist': (RELIABLE_OUT, LATEST)}


def _receiver(out_path: str, samples: int, timeout: float) -> int:
    """Child: subscribe to the four hop topics with the nodes' executor; write latencies."""
    import rclpy
    from geometry_msgs.msg import TwistStamped
    from sensor_msgs.msg import Image, JointState

    from vs_ros.nodes.runtime import make_executor
    rclpy.init(args=[])
    node = rclpy.create_node('bench_floor_receiver')
    clock = node.get_clock()
    lat = {t: [] for t in HOP_TOPICS}
    types = {'image': Image, 'measurements': JointState, 'features': JointState,
             'twist': TwistStamped}
    qos = _qos_pairs()

    cpu = {'t0': None, 'n': 0}

    def cb(topic):
        def f(msg):
            s = msg.header.stamp
            lat[topic].append((clock.now().nanoseconds - (s.sec * 1_000_000_000 + s.nanosec))
                              * 1e-9)
            if cpu['t0'] is None and min(len(v) for v in lat.values()) >= 10:
                cpu['t0'], cpu['n0'] = time.process_time(), sum(len(v) for v in lat.values())
            cpu['t1'], cpu['n1'] = time.process_time(), sum(len(v) for v in lat.values())
        return f

    for t in HOP_TOPICS:
        node.create_subscription(types[t], f'floor/{t}', cb(t), qos[t][1])
    ready = node.create_publisher(JointState, 'floor/ready', qos['twist'][0])
    ex = make_executor()
    ex.add_node(node)
    t0 = time.monotonic()
    last_ready = 0.0
    try:
        while time.monotonic() - t0 < timeout and min(len(v) for v in lat.values()) < samples:
            ex.spin_once(timeout_sec=0.05)
            if time.monotonic() - last_ready > 0.2:    # tell the sender we are here
                ready.publish(JointState())
                last_ready = time.monotonic()
    finally:
        if cpu['t0'] is not None and cpu['n1'] > cpu['n0']:
            lat['cpu_per_message'] = [(cpu['t1'] - cpu['t0']) / (cpu['n1'] - cpu['n0'])]
        Path(out_path).write_text(json.dumps(lat))
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def measure_hops(width: int, height: int, rate_hz: float, samples: int = 150,
                 timeout: float = 60.0, env: dict | None = None) -> dict:
    """
    Return ``{topic: latencies (s)}`` of one hop per message kind (receiver in a child).

    Call inside the private network namespace, with ``env`` the environment
    the nodes get (executor, Fast DDS profile).  Warm-up samples (the first
    10 of each topic) are dropped.
    """
    import tempfile

    import rclpy
    from sensor_msgs.msg import JointState

    from vs_ros.nodes.runtime import make_executor
    out = Path(tempfile.mkdtemp(prefix='vs_ros_floor_')) / 'hops.json'
    child = subprocess.Popen([sys.executable, __file__, '--receiver', str(out),
                              str(samples + 10), str(timeout)],
                             env=env, start_new_session=True)
    msgs = _messages(width, height)
    types = {t: type(m) for t, m in msgs.items()}
    qos = _qos_pairs()
    rclpy.init(args=[])
    node = rclpy.create_node('bench_floor_sender')
    clock = node.get_clock()
    pubs = {t: node.create_publisher(types[t], f'floor/{t}', qos[t][0]) for t in HOP_TOPICS}
    seen = {'ready': False}
    node.create_subscription(JointState, 'floor/ready',
                             lambda _m: seen.__setitem__('ready', True), qos['twist'][1])
    ex = make_executor()
    ex.add_node(node)
    period = 1.0 / max(float(rate_hz), 1.0)
    try:
        t0 = time.monotonic()
        while not seen['ready'] and child.poll() is None and time.monotonic() - t0 < timeout:
            ex.spin_once(timeout_sec=0.05)
        t_end = time.monotonic() + timeout
        nxt = time.monotonic()
        sent, c0 = 0, time.process_time()
        while child.poll() is None and time.monotonic() < t_end:
            for i, t in enumerate(HOP_TOPICS):
                time.sleep(max(0.0, nxt + i * period / 4 - time.monotonic()))
                m = msgs[t]
                m.header.stamp = clock.now().to_msg()
                pubs[t].publish(m)
                sent += 1
            nxt += period
        send_cpu = (time.process_time() - c0) / max(sent, 1)
        child.wait(timeout=10)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        node.destroy_node()
        rclpy.try_shutdown()
    lat = json.loads(out.read_text()) if out.is_file() else {}
    res = {t: np.asarray(lat.get(t, [])[10:]) for t in HOP_TOPICS}
    res['cpu_receive'] = float(lat.get('cpu_per_message', [float('nan')])[0])
    res['cpu_send'] = send_cpu
    return res


def measure_hops_in_process(width: int, height: int, rate_hz: float, samples: int = 150,
                            timeout: float = 60.0) -> dict:
    """
    Return the hops of :func:`measure_hops` between two nodes of **one** process.

    The floor of the composed loop (``vs_ros.nodes.compose``: the four nodes in
    one process, as ``ros2 run vs_ros compose`` or ``vs-ros run --single-process``
    start them): a sender node publishes one message of each kind per period
    from a timer, a quarter period apart, and a receiver node of the same
    process takes them through the same executor (one DDS participant, no
    transport between processes).  ``cpu_hop`` is the process's CPU
    per message (send and take together, conversions included).  Call inside
    the private network namespace.
    """
    import rclpy
    from geometry_msgs.msg import TwistStamped
    from sensor_msgs.msg import Image, JointState

    from vs_ros.nodes.runtime import make_executor
    msgs = _messages(width, height)
    qos = _qos_pairs()
    rclpy.init(args=[])
    sender = rclpy.create_node('bench_floor_sender')
    receiver = rclpy.create_node('bench_floor_receiver')
    clock = receiver.get_clock()
    lat = {t: [] for t in HOP_TOPICS}
    cpu = {'t0': None, 'n0': 0, 't1': None, 'n1': 0}
    types = {'image': Image, 'measurements': JointState, 'features': JointState,
             'twist': TwistStamped}

    def cb(topic):
        def f(msg):
            s = msg.header.stamp
            lat[topic].append((clock.now().nanoseconds - (s.sec * 1_000_000_000 + s.nanosec))
                              * 1e-9)
            n = sum(len(v) for v in lat.values())
            if cpu['t0'] is None and min(len(v) for v in lat.values()) >= 10:
                cpu['t0'], cpu['n0'] = time.process_time(), n
            cpu['t1'], cpu['n1'] = time.process_time(), n
        return f

    for t in HOP_TOPICS:
        receiver.create_subscription(types[t], f'floor/{t}', cb(t), qos[t][1])
    pubs = {t: sender.create_publisher(types[t], f'floor/{t}', qos[t][0]) for t in HOP_TOPICS}
    tick = {'i': 0}

    def send():
        t = HOP_TOPICS[tick['i'] % len(HOP_TOPICS)]
        tick['i'] += 1
        m = msgs[t]
        m.header.stamp = clock.now().to_msg()
        pubs[t].publish(m)

    sender.create_timer(1.0 / max(float(rate_hz), 1.0) / len(HOP_TOPICS), send)
    ex = make_executor()
    ex.add_node(sender)
    ex.add_node(receiver)
    t0 = time.monotonic()
    try:
        while (time.monotonic() - t0 < timeout
               and min(len(v) for v in lat.values()) < samples + 10):
            ex.spin_once(timeout_sec=0.05)
    finally:
        ex.shutdown()
        sender.destroy_node()
        receiver.destroy_node()
        rclpy.try_shutdown()
    res = {t: np.asarray(lat[t][10:]) for t in HOP_TOPICS}
    res['cpu_hop'] = ((cpu['t1'] - cpu['t0']) / (cpu['n1'] - cpu['n0'])
                      if cpu['t0'] is not None and cpu['n1'] > cpu['n0'] else float('nan'))
    return res


# ------------------------------------------------------------------ core work
_CPU = []      # (wall, cpu) medians of the last measure_work, in call order
_WALL = []     # the wall-time samples (s) of the same calls, in call order


def _timed(fn, n: int) -> float:
    """
    Median wall seconds of ``fn()`` over ``n`` calls (after a warm-up).

    The median CPU seconds (this process, all threads) of the same calls is
    appended to :data:`_CPU`: on a loaded machine a call's wall time includes
    the time it waited for a core, its CPU time does not.
    """
    import gc
    for _ in range(min(20, n)):
        fn()
    out = np.empty(n)
    cpu = np.empty(n)
    gc.disable()
    try:
        for i in range(n):
            c = time.process_time()
            t = time.perf_counter()
            fn()
            out[i] = time.perf_counter() - t
            cpu[i] = time.process_time() - c
    finally:
        gc.enable()
    _CPU.append(float(np.median(cpu)))
    _WALL.append(out)
    return float(np.median(out))


#: (node, stage) of the three computations on the loop's latency path
STAGE_NODES = (('feature_extractor', 'extraction'), ('spherical_features', 'features'),
               ('controller', 'control'))


def _paced(sequences: dict, n: int, gap: float) -> tuple[dict, dict, dict]:
    """
    Median wall and CPU seconds of each part, run as a node runs them: in order, once a frame.

    Returns ``(wall medians, CPU medians, wall samples)``, each ``{node: {part: …}}``.

    ``sequences`` = ``{node: [(part, fn), ...]}``; each of the ``n`` frames
    sleeps ``gap`` seconds first (the node idles between frames).  On this VM a
    call after an idle gap costs ~2x the same call repeated back to back (the
    extraction: 2.1-2.5 against 1.1-1.2 ms, whatever the gap from 1 to 33 ms),
    so the back-to-back figure is not what the loop's nodes can pay.
    """
    import gc
    wall = {node: {part: np.empty(n) for part, _ in seq} for node, seq in sequences.items()}
    cpu = {node: {part: np.empty(n) for part, _ in seq} for node, seq in sequences.items()}
    for node, seq in sequences.items():
        for _ in range(5):
            for _part, fn in seq:
                fn()
        gc.disable()
        try:
            for i in range(n):
                time.sleep(gap)
                for part, fn in seq:
                    c = time.process_time()
                    t = time.perf_counter()
                    fn()
                    wall[node][part][i] = time.perf_counter() - t
                    cpu[node][part][i] = time.process_time() - c
        finally:
            gc.enable()
    med = {node: {part: float(np.median(v)) for part, v in d.items()} for node, d in wall.items()}
    return med, {node: {part: float(np.median(v)) for part, v in d.items()}
                 for node, d in cpu.items()}, wall


def measure_work(scenario: Path, calls: int = 100, gap: float = 0.0) -> dict:
    """
    Median seconds of each node's per-frame work, from the row's scenario file.

    Returns ``{'stages': {...}, 'stages_cpu': {...}, 'nodes': {node: {part: s}}}``:
    ``stages`` holds the wall time of the four core computations (for the latency
    floor), ``stages_cpu`` their CPU time; ``nodes`` lists, per node, the CPU time
    of its core work, its message conversions and the (de)serialisation of each
    message it handles.  These are back to back (each part ``calls`` times in a
    row).  With ``gap`` > 0, ``'paced'`` holds the same three dicts measured as
    the loop runs them (:func:`_paced`: each node's parts in order, once a frame,
    after ``gap`` s idle) - the floor the loop can reach on this machine.
    """
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import CameraInfo, Image, JointState

    from vs_ros.core.kinds import make_target
    from vs_ros.core.scenarios.schema import load_scenario
    from vs_ros.core.stages.control_features import ControlFeatureStage
    from vs_ros.core.stages.extraction import make_extraction
    from vs_ros.core.vision.measurement import Measurement
    from vs_ros.core.stages.servo import ServoStage
    from vs_ros.core.stages.simulation import pose_param, SimulationStage
    from vs_ros.core.vision.image_input import as_gray
    from vs_ros.nodes.controller import sample_from_msg
    from vs_ros.ros.camera_info import camera_info_from_model, model_from_camera_info
    from vs_ros.ros.conversions import (features_to_msg, image_to_numpy, msg_to_features,
                                        msg_to_pose, msg_to_twist, numpy_to_image, pose_to_msg,
                                        twist_to_msg)

    p = load_scenario(scenario)
    sp, ep, fp, cp = (p['sim_robot'], p['feature_extractor'], p['spherical_features'],
                      p['controller'])
    sim = SimulationStage.from_params(sp)
    img = sim.render()
    image_msg = numpy_to_image(img, 'mono8')
    info_msg = camera_info_from_model(sim.camera_estimate, 'camera_optical_frame')
    pose_msg = pose_to_msg(sim.pose)
    camera = model_from_camera_info(info_msg)
    target = make_target(ep)
    ext = make_extraction(ep, target, camera, pose_param(ep['desired_pose']))
    meas = ext.process(as_gray(image_to_numpy(image_msg), 'mono8'))
    meas_msg = features_to_msg(meas.labels, meas.values, velocity=meas.quality)
    pr = fp['point_cloud.pairs']
    fstage = ControlFeatureStage(
        fp['feature'], make_target(fp), fp['depth.source'], fp['depth.constant'],
        fp['radius.estimate'],
        **({'cloud_pairs': ((pr[0], pr[1]), (pr[2], pr[3])),
            'cloud_frame': tuple(fp['point_cloud.frame'])}
           if fp['feature'].startswith('point_') else {}))
    fstage.configure(fp['depth.source'], fp['depth.constant'], fp['radius.estimate'],
                     fp['depth.scale'])
    desired = fstage.desired(pose_param(fp['desired_pose']))
    oTc = sim.pose

    def features():
        labels, values, quality, _ = msg_to_features(meas_msg)
        m = Measurement(labels, values, quality)
        return fstage.compute(m, camera, oTc)
    sample = features()
    feat_msg = features_to_msg(sample.labels, sample.s, effort=sample.L)
    feat_out = JointState()             # the node fills one output message every frame
    servo = ServoStage(law=cp['law'], lam=cp['lambda'], blend_k=cp['blend_k'],
                       sv_threshold=cp['sv_threshold'], max_linear=cp['max_linear'],
                       max_angular=cp['max_angular'],
                       convergence_tolerance=cp['convergence_tolerance'],
                       stop_on_convergence=cp['stop_on_convergence'], dof=cp['dof'])
    servo.set_desired(desired)
    out = servo.step(sample)
    tw_msg = twist_to_msg(out.twist, stamped=True)
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    diag = DiagnosticArray()
    st = DiagnosticStatus()
    st.name, st.message = 'vs_ros/controller', 'running'
    st.values = [KeyValue(key=k, value='0.000000') for k in ('error_norm', 'cond', 'rank')]
    diag.status = [st]

    pub_node = _publish_context()

    def ser(msg):
        # what the node's publish() costs: the message's conversion to C and its CDR
        # serialisation (a publisher without subscribers).  rclpy.serialization's
        # serialize_message costs as much for the small messages but 15-20x more for an
        # Image (0.7 against 0.04 ms at VGA), which is not what a publishing node pays
        if pub_node is None:
            return lambda: serialize_message(msg)
        pub = pub_node.create_publisher(type(msg), f'floor_ser/{type(msg).__name__}_{id(msg)}',
                                        1)
        return lambda: pub.publish(msg)

    def deser(msg):
        data, cls = serialize_message(msg), type(msg)
        return lambda: deserialize_message(data, cls)

    n = calls

    def T(fn, calls):
        """CPU seconds (median) of ``fn()``."""
        _timed(fn, calls)
        return _CPU[-1]

    # each node's parts, in the order it runs them per frame (the measurements' CameraInfo
    # is sent only to a subscriber: none in the loop's rows)
    work = {
        'extraction': lambda: ext.process(as_gray(image_to_numpy(image_msg), 'mono8')),
        'features': features,
        'control': lambda: servo.step(sample_from_msg(feat_msg)),
    }
    sequences = {
        'sim_robot': [
            ('deser TwistStamped', deser(tw_msg)), ('twist in', lambda: msg_to_twist(tw_msg)),
            ('render', sim.render), ('image conversion', lambda: numpy_to_image(img, 'mono8')),
            ('pose conversion', lambda: pose_to_msg(sim.pose)),
            ('ser Image', ser(image_msg)), ('ser CameraInfo', ser(info_msg)),
            ('ser PoseStamped', ser(pose_msg))],
        'feature_extractor': [
            ('deser Image', deser(image_msg)), ('deser CameraInfo', deser(info_msg)),
            ('extraction', work['extraction']),
            ('measurement conversion', lambda: features_to_msg(meas.labels, meas.values,
                                                               velocity=meas.quality)),
            ('ser JointState', ser(meas_msg))],
        'spherical_features': [
            ('deser JointState', deser(meas_msg)), ('deser CameraInfo', deser(info_msg)),
            ('deser PoseStamped', deser(pose_msg)), ('pose in', lambda: msg_to_pose(pose_msg)),
            ('features', work['features']),
            ('features conversion', lambda: features_to_msg(sample.labels, sample.s,
                                                            effort=sample.L, out=feat_out)),
            ('ser JointState', ser(feat_msg))],
        'controller': [
            ('deser JointState', deser(feat_msg)), ('control', work['control']),
            ('twist conversion', lambda: twist_to_msg(out.twist, stamped=True)),
            ('ser TwistStamped', ser(tw_msg)), ('ser DiagnosticArray', ser(diag))],
    }
    stages = {'render': _timed(sim.render, max(10, n // 4)),
              **{k: _timed(fn, n) for k, fn in work.items()}}
    stage_cpu = dict(zip(stages, _CPU[-4:]))
    samples = {k: v.tolist() for k, v in zip(stages, _WALL[-4:]) if k != 'render'}
    del _WALL[:]
    nodes = {node: {part: stage_cpu[part] if part in stage_cpu else T(fn, n)
                    for part, fn in seq} for node, seq in sequences.items()}
    paced = None
    if gap > 0:
        wall, cpu, wall_samples = _paced(sequences, n, gap)
        paced = {'gap': gap, 'stages': {'render': wall['sim_robot']['render'],
                                        **{k: wall[nd][k] for nd, k in STAGE_NODES}},
                 'stage_samples': {k: wall_samples[nd][k].tolist() for nd, k in STAGE_NODES},
                 'stages_cpu': {'render': cpu['sim_robot']['render'],
                                **{k: cpu[nd][k] for nd, k in STAGE_NODES}},
                 'nodes': cpu}
    del JointState, CameraInfo, Image, PoseStamped, TwistStamped   # imported for the types
    if pub_node is not None:
        ctx = pub_node.context
        pub_node.destroy_node()
        ctx.try_shutdown()
    out = {'stages': stages, 'stages_cpu': stage_cpu, 'nodes': nodes,
           'stage_samples': samples}
    if paced is not None:
        out['paced'] = paced
    return out


def _publish_context():
    """Return a node in a private context for :func:`measure_work`'s publish costs (netns)."""
    if os.environ.get('VS_ROS_IN_NETNS') != '1':
        return None           # no DDS participant outside the private network namespace
    import rclpy
    ctx = rclpy.Context()
    rclpy.init(args=[], context=ctx)
    return rclpy.create_node('bench_floor_publish_cost', context=ctx)


#: messages a node takes and sends per frame in the 4-point loop (status: ≤ 10 Hz, not counted)
MESSAGES_PER_FRAME = {'sim_robot': (1, 3), 'feature_extractor': (2, 1),
                      'spherical_features': (3, 1), 'controller': (1, 1)}


def latency_floor(hops: dict, stages: dict) -> float:
    """Median hop of each message + extraction + features + control (seconds)."""
    h = {t: float(np.median(hops[t])) if len(hops[t]) else float('nan') for t in HOP_TOPICS}
    return (h['image'] + stages['extraction'] + h['measurements'] + stages['features']
            + h['features'] + stages['control'] + h['twist'])


def latency_floor_spread(hops: dict, stage_samples: dict, quantiles=(50.0, 99.0),
                         draws: int = 20000, seed: int = 0) -> dict:
    """
    Percentiles (s) of the latency floor with each part's own spread, not only its median.

    The floor's parts are sampled separately (each hop ``hops[t]``, each stage's
    ``stage_samples[stage]``, seconds); a loop that paid exactly these parts, each
    with its own variability, would have the latency of a sum of independent draws,
    one from each part.  ``draws`` such sums (a fixed ``seed``: the same samples give
    the same figures) give its percentiles: the p99 the loop would have with nothing
    of its own added.  ``{'p50': …, 'p99': …}`` for the default ``quantiles``.
    """
    parts = [np.asarray(hops[t], dtype=float) for t in HOP_TOPICS]
    parts += [np.asarray(stage_samples[k], dtype=float) for _node, k in STAGE_NODES]
    if any(p.size == 0 for p in parts):
        return {f'p{q:g}': float('nan') for q in quantiles}
    rng = np.random.default_rng(seed)
    total = sum(p[rng.integers(0, p.size, draws)] for p in parts)
    return {f'p{q:g}': float(np.percentile(total, q)) for q in quantiles}


def main(argv=None) -> int:
    """Child entry points (``--receiver``), or print the floors of a scenario."""
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == '--receiver':
        return _receiver(argv[1], int(argv[2]), float(argv[3]))
    import argparse
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--config', default=str(ROOT / 'config' / 'four_points_45deg.yaml'))
    ap.add_argument('--rate', type=float, default=30.0)
    ap.add_argument('--gap', type=float, default=0.01,
                    help='idle seconds before each frame of the paced work (0: none)')
    a = ap.parse_args(argv)
    w = measure_work(Path(a.config), gap=a.gap)
    w.pop('stage_samples')
    w.get('paced', {}).pop('stage_samples', None)
    print(json.dumps(w, indent=1))
    if os.environ.get('VS_ROS_IN_NETNS') == '1':
        hops = measure_hops(640, 480, a.rate)
        print('CPU per message: receive', hops['cpu_receive'], 'send', hops['cpu_send'])
        for t in HOP_TOPICS:
            v = hops[t]
            print(t, f'p50 {np.median(v) * 1e3:.3f} ms p99 {np.percentile(v, 99) * 1e3:.3f} ms'
                  if len(v) else 'no samples')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
