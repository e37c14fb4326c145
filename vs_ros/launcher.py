"""
Start the four vs_ros nodes as separate processes and watch the loop converge.

What ``vs-ros run <config>`` does on machines without ``ros2 launch``: each
node is its own OS process (its own process group, so a stop signal reaches
everything it started), all given the same parameter file; a small monitor
node in this process subscribes to the controller's ``status`` and the
simulator's ground-truth ``camera/pose``, prints progress, and decides the
outcome.
"""

from __future__ import annotations

from dataclasses import dataclass
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np

from .core.geometry.se3 import inv, pose_error
from .core.scenarios.runner import ROTATION_TOL, TRANSLATION_TOL
from .core.scenarios.schema import load_scenario, NODES
from .core.stages.simulation import pose_param

NODE_MODULES = {n: f'vs_ros.nodes.{n}' for n in NODES + ('compose',)}


def node_command(node: str, params_file: str | Path, extra: list[str] | None = None) -> list:
    """Command line that runs one node with a parameter file."""
    return [sys.executable, '-m', NODE_MODULES[node], '--ros-args', '--params-file',
            str(params_file)] + list(extra or [])


#: set to ``0`` (or ``off``/``no``/``false``) to keep Fast DDS's defaults for the nodes
FASTDDS_PROFILE_ENV = 'VS_ROS_FASTDDS_PROFILE'
_PROFILE_VARS = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')


def fastdds_profile() -> Path | None:
    """Return the shipped ``config/fastdds_shm.xml`` (source tree or share dir), if found."""
    here = Path(__file__).resolve().parents[1] / 'config' / 'fastdds_shm.xml'
    if here.is_file():
        return here
    try:
        from ament_index_python.packages import get_package_share_directory
        shared = Path(get_package_share_directory('vs_ros')) / 'config' / 'fastdds_shm.xml'
    except Exception:  # noqa: BLE001 - not installed with ament: no profile
        return None
    return shared if shared.is_file() else None


def child_environment(env=None) -> dict:
    """
    Return the environment of a node process: ours, plus the Fast DDS SHM profile.

    ``FASTRTPS_DEFAULT_PROFILES_FILE`` is set to :func:`fastdds_profile` (a
    32 MB shared-memory segment, so large images cross in one piece;
    docs/PERFORMANCE.md) only when the user set neither it nor
    ``FASTDDS_DEFAULT_PROFILES_FILE``, the RMW is Fast DDS (the default) and
    ``VS_ROS_FASTDDS_PROFILE`` is not ``0``.  This process's own environment
    is never changed.
    """
    env = dict(os.environ if env is None else env)
    if env.get(FASTDDS_PROFILE_ENV, '1').strip().lower() in ('0', 'off', 'no', 'false'):
        return env
    if any(env.get(v) for v in _PROFILE_VARS):
        return env
    if env.get('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp') not in ('', 'rmw_fastrtps_cpp'):
        return env
    profile = fastdds_profile()
    if profile is not None:
        env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(profile)
    return env


class NodeProcesses:
    """The node processes of one run; stops them by process group."""

    def __init__(self):
        self.procs: dict[str, subprocess.Popen] = {}

    def start(self, node: str, params_file, log_dir: Path | None = None, extra=None):
        """Start ``node`` in its own session; stdout/stderr to a log file when given."""
        out = subprocess.DEVNULL
        if log_dir is not None:
            log_dir.mkdir(parents=True, exist_ok=True)
            out = open(log_dir / f'{node}.log', 'w')
        self.procs[node] = subprocess.Popen(node_command(node, params_file, extra),
                                            stdout=out, stderr=subprocess.STDOUT,
                                            env=child_environment(),
                                            start_new_session=True)
        return self.procs[node]

    def stop(self, node: str, timeout: float = 10.0) -> None:
        """SIGINT the node's process group, then SIGKILL if it does not exit."""
        p = self.procs.pop(node, None)
        if p is None or p.poll() is not None:
            return
        try:
            os.killpg(p.pid, signal.SIGINT)
            p.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
        except ProcessLookupError:
            pass

    def stop_all(self) -> None:
        """Stop every node."""
        for n in list(self.procs):
            self.stop(n)

    def dead(self) -> list[str]:
        """Names of nodes that exited."""
        return [n for n, p in self.procs.items() if p.poll() is not None]


@dataclass
class RunOutcome:
    """What the monitor saw."""

    converged: bool
    iterations: int
    translation_error: float
    rotation_error: float
    reason: str

    def summary(self) -> str:
        """One line: converged yes/no, iterations, final pose error."""
        return (f'converged: {"yes" if self.converged else "no"}, iterations: {self.iterations}, '
                f'final pose error: {self.translation_error * 1e3:.3f} mm, '
                f'{np.rad2deg(self.rotation_error):.4f} deg ({self.reason})')


#: topics published by the nodes other than the simulator (what a recorder must see first)
_NODE_TOPICS = ('measurements', 'features', 'features/desired', 'cmd_twist', 'status')


def _wait_for_publishers(executor, node, topics, timeout: float) -> bool:
    """Spin until every topic in ``topics`` has a discovered publisher (or ``timeout`` s)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if all(node.count_publishers(t) > 0 for t in topics):
            return True
        executor.spin_once(timeout_sec=0.05)
    return False


def _wait_until(executor, done, timeout: float) -> bool:
    """Spin until ``done()`` (or ``timeout`` s)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if done():
            return True
        executor.spin_once(timeout_sec=0.05)
    return False


def run_scenario(config: str | Path, timeout: float = 120.0, log_dir: Path | None = None,
                 quiet: bool = False, record: str | None = None,
                 single_process: bool = False) -> RunOutcome:
    """Run the four nodes on ``config`` until the camera reaches the desired pose."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped
    from rclpy.executors import SingleThreadedExecutor

    from .ros.conversions import msg_to_pose
    from .ros.qos import RELIABLE

    params = load_scenario(config)  # validate before starting anything
    oTc_star = inv(pose_param(params['controller']['desired_pose']))
    procs = NodeProcesses()
    rclpy.init(args=[])
    node = rclpy.create_node('vs_ros_monitor')
    state = {'pose': None, 'status': None, 'err': float('nan'), 'frames': 0, 'commands': 0,
             'iterations': None, 'rank': 0}

    def on_pose(msg):
        state['pose'] = msg_to_pose(msg)
        state['frames'] += 1

    def on_status(msg):
        if msg.status:
            vals = {kv.key: kv.value for kv in msg.status[0].values}
            state['status'] = vals.get('status')
            state['err'] = float(vals.get('error_norm', 'nan'))
            state['rank'] = int(vals.get('rank', '0') or 0)
            # the controller's own count of the motions until it first converged: exact
            # even when this monitor falls behind, and not inflated by the steps the loop
            # runs between convergence and this monitor noticing it
            if 'iterations' in vals:
                state['iterations'] = int(vals['iterations'] or 0)

    node.create_subscription(PoseStamped, 'camera/pose', on_pose, RELIABLE)
    node.create_subscription(DiagnosticArray, 'status', on_status, RELIABLE)

    def on_cmd(msg):
        t = msg.twist if hasattr(msg, 'twist') else msg
        if any((t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z)):
            state['commands'] += 1  # the iterations: control steps that commanded a motion

    from geometry_msgs.msg import Twist, TwistStamped
    stamped = params['controller']['cmd_type'] == 'twist_stamped'
    node.create_subscription(TwistStamped if stamped else Twist, 'cmd_twist', on_cmd, RELIABLE)
    recorder = None
    if record:
        import json

        from .bag.record import BagRecorder
        from .bag.topics import TARGET_POINTS_KEY
        from .core.kinds import make_target
        target = make_target(params['controller'])
        from .bag.scene import run_metadata
        meta = run_metadata(config)       # scenario, machine: for vs-ros plot and its report
        if target.kind == 'points':      # the plots draw the target in the 3D path
            meta[TARGET_POINTS_KEY] = json.dumps(target.points_o.tolist())
        recorder = BagRecorder(node, record, metadata=meta)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    outcome = RunOutcome(False, 0, float('nan'), float('nan'), 'timeout')
    try:
        order = (('compose',) if single_process else
                 ('controller', 'spherical_features', 'feature_extractor', 'sim_robot'))
        for n in order:
            if n == 'sim_robot' and recorder is not None:
                # the loop starts with the first frame and can be over in a second: let
                # the recorder discover the other nodes' publishers first (it then only
                # has to discover the simulator's, as the extractor does)
                _wait_for_publishers(executor, node, _NODE_TOPICS, 20.0)
            if n == 'sim_robot' and params['feature_extractor']['tracker.command_dt'] != 0:
                # the extractor predicts each frame from the command before it: let the
                # controller's cmd_twist and the extractor's subscription be discovered
                # before the first frame (a missed command costs a re-identification)
                _wait_for_publishers(executor, node, ('cmd_twist',), 20.0)
                _wait_until(executor, lambda: node.count_subscribers('cmd_twist') >= 2, 20.0)
            procs.start(n, config, log_dir)
        t0 = time.monotonic()
        last_print = 0.0
        while time.monotonic() - t0 < timeout:
            executor.spin_once(timeout_sec=0.05)
            dead = procs.dead()
            if dead:
                outcome.reason = f'node(s) exited: {", ".join(dead)}'
                break
            if state['pose'] is None:
                continue
            t_err, r_err = pose_error(state['pose'], oTc_star)
            outcome = RunOutcome(False, state['iterations'] or state['commands'], t_err, r_err,
                                 'running')
            now = time.monotonic()
            if not quiet and now - last_print > 1.0:
                last_print = now
                rate = state['frames'] / max(now - t0, 1e-9)
                print(f'[vs-ros] t={now - t0:5.1f}s commands={state["commands"]:5d} '
                      f'|e|={state["err"]:.3e} pose error {t_err * 1e3:8.3f} mm '
                      f'{np.rad2deg(r_err):7.3f} deg  {rate:6.1f} frames/s', flush=True)
            # features that fix the whole pose (rank 6) must bring the camera to the desired
            # pose; fewer (a sphere's 3) only fix what they see
            at_goal = (t_err < TRANSLATION_TOL and r_err < ROTATION_TOL) or 0 < state['rank'] < 6
            if state['status'] == 'converged' and at_goal:
                outcome = RunOutcome(True, state['iterations'] or state['commands'], t_err,
                                     r_err, 'converged')
                break
        else:
            outcome.reason = f'no convergence within {timeout:g} s'
    finally:
        procs.stop_all()
        if recorder is not None:
            from .bag.topics import RESULT_KEY
            recorder.set_custom_data(RESULT_KEY, outcome.summary())
            recorder.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return outcome
