"""
Watch a closed loop until it converges; print one JSON line (run on the "robot host").

Usage: monitor_loop.py <params.yaml> <timeout_s>.  Subscribes the controller's
``status`` and the simulator's ``camera/pose``; the loop has converged when the
controller says so and the camera is within 1 mm / 0.05° of the desired pose.
"""

import json
import sys
import time

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor


def main() -> int:
    """Entry point."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped
    from vs_ros.core.geometry.se3 import inv, pose_error
    from vs_ros.core.scenarios.schema import load_scenario
    from vs_ros.core.stages.simulation import pose_param
    from vs_ros.ros.conversions import msg_to_pose
    from vs_ros.ros.qos import RELIABLE
    params = load_scenario(sys.argv[1])
    timeout = float(sys.argv[2])
    star = inv(pose_param(params['controller']['desired_pose']))
    rclpy.init(args=[])
    node = rclpy.create_node('vs_ros_loop_monitor')
    st = {'pose': None, 'status': None, 'commands': 0, 't_first': None, 'frames': 0}

    def on_pose(msg):
        st['pose'] = msg_to_pose(msg)
        st['frames'] += 1

    def on_status(msg):
        vals = {kv.key: kv.value for kv in msg.status[0].values} if msg.status else {}
        st['status'] = vals.get('status')
        st['commands'] += 1
        if st['t_first'] is None:
            st['t_first'] = time.monotonic()
    node.create_subscription(PoseStamped, 'camera/pose', on_pose, RELIABLE)
    node.create_subscription(DiagnosticArray, 'status', on_status, RELIABLE)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    t0 = time.monotonic()
    out = {'converged': False}
    while time.monotonic() - t0 < timeout:
        ex.spin_once(timeout_sec=0.05)
        if st['pose'] is None or st['status'] != 'converged':
            continue
        t_err, r_err = pose_error(st['pose'], star)
        if t_err < 1e-3 and np.rad2deg(r_err) < 0.05:
            out = {'converged': True, 'translation_error_m': t_err,
                   'rotation_error_deg': float(np.rad2deg(r_err))}
            break
    now = time.monotonic()
    out.update(commands=st['commands'], frames=st['frames'],
               loop_seconds=(now - st['t_first']) if st['t_first'] else None,
               discovery_seconds=(st['t_first'] - t0) if st['t_first'] else None)
    print(json.dumps(out), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if out['converged'] else 1


if __name__ == '__main__':
    raise SystemExit(main())
