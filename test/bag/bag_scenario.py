"""
Write a bag as ``vs-ros run --record`` would for a scenario file, without DDS.

The camera moves on the SE(3) geodesic from the scenario's initial pose to
its desired pose in ``n`` lockstep iterations: ``camera/pose`` (oTc), a
non-zero ``cmd_twist`` per motion with the pose's stamp, and ``status``
reporting the controller's count; the scenario YAML, result and machine are
in ``custom_data`` (:func:`vs_ros.bag.scene.run_metadata`).  No images, so
the plots render the initial and final images from the scenario.
"""

from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

from vs_ros.bag import topics as T
from vs_ros.bag.scene import run_metadata
from vs_ros.core.geometry.se3 import exp_se3, inv, log_se3, pose_from_tu

TS = get_typestore(Stores.ROS2_JAZZY)
BASE = 1_800_000_000 * 10 ** 9


def _quat(R):
    from scipy.spatial.transform import Rotation
    return Rotation.from_matrix(R).as_quat()      # x, y, z, w


def geodesic(config, n: int) -> np.ndarray:
    """(n, 4, 4) poses oTc from the scenario's initial to its desired pose."""
    import yaml
    doc = yaml.safe_load(Path(config).read_text())
    sim = doc['sim_robot']['ros__parameters']
    shared = doc.get('/**', {}).get('ros__parameters', {})
    desired = shared.get('desired_pose') or doc['controller']['ros__parameters']['desired_pose']
    oT0 = inv(pose_from_tu(sim['initial_pose'][:3], sim['initial_pose'][3:]))
    oT1 = inv(pose_from_tu(desired[:3], desired[3:]))
    xi = log_se3(inv(oT0) @ oT1)
    return np.array([oT0 @ exp_se3(xi * k / (n - 1)) for k in range(n)])


def stamp(i: int) -> int:
    """Header stamp of iteration ``i`` (lockstep: one simulated second each)."""
    return BASE + i * 10 ** 9


def write_scenario_bag(path, config, n: int = 12, law: str = 'current',
                       active_laws=None) -> np.ndarray:
    """Write the bag (see the module doc); return the poses."""
    poses = geodesic(config, n)
    ty = TS.types
    V = ty['geometry_msgs/msg/Vector3']

    def header(i):
        return ty['std_msgs/msg/Header'](
            stamp=ty['builtin_interfaces/msg/Time'](sec=stamp(i) // 10 ** 9, nanosec=0),
            frame_id='world')
    meta = run_metadata(config)
    meta[T.RESULT_KEY] = f'converged: yes, iterations: {n - 1} (synthetic)'
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        for k, v in meta.items():
            w.set_custom_data(k, v)
        c_pose = w.add_connection('/camera/pose', 'geometry_msgs/msg/PoseStamped', typestore=TS)
        c_cmd = w.add_connection('/cmd_twist', 'geometry_msgs/msg/TwistStamped', typestore=TS)
        c_st = w.add_connection('/status', 'diagnostic_msgs/msg/DiagnosticArray', typestore=TS)
        for i, oTc in enumerate(poses):
            q = _quat(oTc[:3, :3])
            p = oTc[:3, 3]
            pose = ty['geometry_msgs/msg/PoseStamped'](header=header(i), pose=ty[
                'geometry_msgs/msg/Pose'](position=ty['geometry_msgs/msg/Point'](*p),
                                          orientation=ty['geometry_msgs/msg/Quaternion'](*q)))
            w.write(c_pose, stamp(i), TS.serialize_cdr(pose, 'geometry_msgs/msg/PoseStamped'))
            last = i == n - 1
            twist = np.zeros(6) if last else log_se3(inv(poses[i]) @ poses[i + 1])
            tw = ty['geometry_msgs/msg/TwistStamped'](header=header(i), twist=ty[
                'geometry_msgs/msg/Twist'](linear=V(*twist[:3]), angular=V(*twist[3:])))
            w.write(c_cmd, stamp(i) + 1, TS.serialize_cdr(tw, 'geometry_msgs/msg/TwistStamped'))
            values = {'status': 'converged' if last else 'running', 'law': law,
                      'iterations': str(min(i + 1, n - 1)), 'commands': str(min(i + 1, n - 1)),
                      'condition_number': repr(10.0 + i),
                      'error_norm': repr(0.5 ** i)}
            if active_laws is not None:
                values['active_law'] = active_laws[i]
            KV = ty['diagnostic_msgs/msg/KeyValue']
            st = ty['diagnostic_msgs/msg/DiagnosticStatus'](
                level=0, name='vs_ros/controller', message='', hardware_id='',
                values=[KV(key=k, value=v) for k, v in values.items()])
            arr = ty['diagnostic_msgs/msg/DiagnosticArray'](header=header(i), status=[st])
            w.write(c_st, stamp(i) + 2,
                    TS.serialize_cdr(arr, 'diagnostic_msgs/msg/DiagnosticArray'))
    return poses
