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

from collections import deque
from dataclasses import dataclass
import os
from pathlib import Path
import re
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

from .core.geometry.se3 import inv, pose_error
from .core.loop.engine import summary_line
from .core.loop.stops import ROTATION_TOL, TRANSLATION_TOL
from .core.scenarios.controlled_dof import controlled_dof, ControlledDof
from .core.scenarios.schema import load_scenario, NODES, read_yaml, section_node, TOOL_NODES
from .core.stages.simulation import pose_param

NODE_MODULES = {n: f'vs_ros.nodes.{n}' for n in NODES + TOOL_NODES + ('compose',)}


def node_command(node: str, params_file: str | Path, extra: list[str] | None = None,
                 namespace: str | None = None) -> list:
    """Command line that runs one node with a parameter file (in ``namespace``)."""
    ns = ['-r', f'__ns:={namespace}'] if namespace else []
    return [sys.executable, '-m', NODE_MODULES[node], '--ros-args', '--params-file',
            str(params_file)] + ns + list(extra or [])


_NAMESPACE_RE = re.compile(r'^(/[A-Za-z_][A-Za-z0-9_]*)+$')


def unique_namespace() -> str:
    """Return a ROS namespace no other run on this host uses: ``/vs_ros_<pid>_<hex>``."""
    return f'/vs_ros_{os.getpid()}_{secrets.token_hex(3)}'


def check_namespace(namespace: str) -> str:
    """Return ``namespace`` absolute (``/a/b``); ValueError when it is not a ROS namespace."""
    ns = '/' + namespace.strip().strip('/')
    if not _NAMESPACE_RE.match(ns):
        raise ValueError(f'invalid ROS namespace {namespace!r} (letters, digits, _ and /; '
                         'a name does not start with a digit)')
    return ns


def namespaced_parameter_file(config: str | Path, namespace: str, out_dir: Path,
                              overrides: dict | None = None) -> Path:
    """
    Write ``config`` with its node sections under ``namespace``; return the new file.

    rcl matches a section ``sim_robot:`` against the node's fully qualified
    name, so it does not apply to ``/run1/sim_robot``; the copy names the
    sections ``/run1/sim_robot`` (``/**`` stays as it is).  ``overrides``
    ``{node: {name: value}}`` are set in the nodes' sections (added if absent).
    """
    import yaml
    doc = read_yaml(config)
    out = {}
    for section, body in doc.items():
        node = section_node(section)
        out['/**' if node == '**' else f'{namespace}/{node}'] = body
    for node, values in (overrides or {}).items():
        body = out.setdefault(f'{namespace}/{node}', {})
        if not isinstance(body.get('ros__parameters'), dict):
            body['ros__parameters'] = {}
        body['ros__parameters'].update(values)
    path = out_dir / Path(config).name
    path.write_text(yaml.safe_dump(out, sort_keys=False), encoding='utf-8')
    return path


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


@dataclass
class LaunchPlan:
    """What ``launch/servo.launch.py`` starts: the environment, the parameter file, the nodes."""

    #: environment variables to set for the nodes (the Fast DDS profile)
    env: dict
    #: the parameter file every node reads (the scenario, or its namespaced copy)
    params_file: Path
    namespace: str
    #: executables to start: the four nodes, or ``('compose',)``
    executables: tuple


def launch_plan(config: str | Path, out_dir: Path, namespace: str = '',
                overlay_rate: str = '', profile: str = 'auto', single_process: bool = False,
                env=None) -> LaunchPlan:
    """
    Resolve the launch file's arguments; ParameterError / ValueError at once when one is wrong.

    ``config`` must be a readable parameter file (a missing path is an error,
    not a run on defaults).  ``namespace`` (``''`` = none) moves every node and
    topic; the file's node sections are rewritten under it
    (:func:`namespaced_parameter_file`).  ``overlay_rate`` (``''`` = the file's)
    sets ``feature_extractor``'s ``overlay.rate_hz``.  ``profile``: ``auto`` =
    the shipped shared-memory profile unless the user set one
    (:func:`child_environment`), ``none`` = Fast DDS's defaults, else a file.
    """
    from .core.params import ParameterError
    config, out_dir = Path(str(config)).expanduser(), Path(out_dir)
    if not config.is_file():
        raise ParameterError(f'config: parameter file not found: {config}')
    if not isinstance(read_yaml(config), dict):
        raise ParameterError(f'{config}: top level must be a mapping of node names')
    ns = check_namespace(namespace) if namespace.strip().strip('/') else ''
    overrides = {}
    if str(overlay_rate).strip():
        try:
            rate = float(overlay_rate)
        except ValueError:
            raise ParameterError(f'overlay_rate: not a number: {overlay_rate!r}') from None
        overrides = {'feature_extractor': {'overlay.rate_hz': rate}}
    params_file = config
    if ns or overrides:
        out_dir.mkdir(parents=True, exist_ok=True)
        params_file = namespaced_parameter_file(config, ns, out_dir, overrides)
    base = dict(os.environ if env is None else env)
    chosen = str(profile).strip()
    if chosen.lower() in ('none', 'off', 'false', '0', ''):
        extra = {}
    elif chosen.lower() == 'auto':
        full = child_environment(base)
        extra = {k: full[k] for k in _PROFILE_VARS if k in full and full[k] != base.get(k)}
    else:
        if not Path(chosen).is_file():
            raise ParameterError(f'fastdds_profile: file not found: {chosen}')
        extra = {'FASTRTPS_DEFAULT_PROFILES_FILE': str(Path(chosen).resolve())}
    return LaunchPlan(extra, Path(params_file), ns,
                      ('compose',) if single_process else tuple(NODES))


class NodeProcesses:
    """The node processes of one run; stops them by process group."""

    def __init__(self, namespace: str | None = None):
        self.procs: dict[str, subprocess.Popen] = {}
        self.namespace = namespace

    def start(self, node: str, params_file, log_dir: Path | None = None, extra=None):
        """Start ``node`` in its own session; stdout/stderr to a log file when given."""
        out = subprocess.DEVNULL
        if log_dir is not None:
            log_dir.mkdir(parents=True, exist_ok=True)
            out = open(log_dir / f'{node}.log', 'w')
        self.procs[node] = subprocess.Popen(node_command(node, params_file, extra,
                                                         self.namespace),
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
    #: what the features control (None: not known); the errors above are then the full ones
    dof: ControlledDof | None = None
    controlled_error: tuple[float, float] | None = None
    namespace: str = ''
    #: robot.type arm: the closest approach to a joint limit seen on joint_states
    arm: str = ''

    def summary(self) -> str:
        """One line: converged yes/no, iterations, final pose error (in the controlled DOF)."""
        line = summary_line(self.converged, self.iterations, self.translation_error,
                            self.rotation_error, self.reason, self.dof, self.controlled_error)
        return f'{line}; {self.arm}' if self.arm else line


class ArmWatch:
    """The monitor's view of an arm's joints: the closest approach to a limit, the limits hit."""

    def __init__(self, arm):
        """Watch the joints of ``arm`` (a :class:`~.core.arm.kinematics.SerialArm`)."""
        self.arm = arm
        self.min_margin = None          # (joint, rad, fraction)
        self.hits: list = []            # (frame, joint, side), first frame per joint and side
        self.frames = 0

    @classmethod
    def for_params(cls, params) -> 'ArmWatch | None':
        """Return a watch when the scenario's robot is an arm, else None."""
        sp = params['sim_robot']
        if sp.get('robot.type') != 'arm':
            return None
        from .core.arm.models import make_arm
        return cls(make_arm(sp['arm.model']))

    def on_joint_states(self, msg) -> None:
        """Record one joint state (names in any order; a malformed one is skipped)."""
        index = {n: i for i, n in enumerate(msg.name)}
        try:
            q = np.array([msg.position[index[n]] for n in self.arm.joint_names], dtype=float)
        except (KeyError, IndexError):
            return
        if not np.isfinite(q).all():
            return
        self.frames += 1
        m = self.arm.nearest_limit(q)
        if self.min_margin is None or m[2] < self.min_margin[2]:
            self.min_margin = m
        seen = {(j, s) for _, j, s in self.hits}
        for j in np.flatnonzero(q <= self.arm.q_min):
            if (int(j), 'min') not in seen:
                self.hits.append((self.frames, int(j), 'min'))
        for j in np.flatnonzero(q >= self.arm.q_max):
            if (int(j), 'max') not in seen:
                self.hits.append((self.frames, int(j), 'max'))

    def summary(self) -> str:
        """Return the summary's joint-limit part (as ``vs-ros sim`` prints it)."""
        if self.min_margin is None:
            return 'no joint_states seen'
        from .core.arm.simulated import limits_summary
        return limits_summary(self.arm, self.min_margin, [(f - 1, j, s) for f, j, s in self.hits])


#: topics published by the nodes other than the simulator (what a recorder must see first)
_NODE_TOPICS = ('measurements', 'features', 'features/desired', 'cmd_twist', 'status')

#: frames/s is averaged over this many seconds of the newest frames
RATE_WINDOW = 2.0
#: the name of this launcher's own node (the progress monitor and the recorder)
MONITOR_NODE = 'vs_ros_monitor'


def _wait_for_publishers(executor, node, topics, timeout: float) -> bool:
    """Spin until every topic in ``topics`` has a discovered publisher (or ``timeout`` s)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if all(node.count_publishers(t) > 0 for t in topics):
            return True
        _spin_once(executor)
    return False


def _wait_until(executor, done, timeout: float) -> bool:
    """Spin until ``done()`` (or ``timeout`` s)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if done():
            return True
        _spin_once(executor)
    return False


class NodeMessages:
    """
    The nodes' warnings and errors from ``/rosout``, for the CLI output.

    Only the loggers of this run's namespace; each distinct message (numbers
    masked) once.
    """

    WARN, ERROR = 30, 40

    def __init__(self, namespace: str, quiet: bool):
        self.prefix = namespace.strip('/').replace('/', '.') + '.'
        self.quiet = quiet
        self._seen: set[str] = set()
        self.errors: list[str] = []
        self.warnings: list[str] = []

    def on_log(self, msg) -> None:
        """rcl_interfaces/Log callback: print new warnings (unless quiet) and errors."""
        if not msg.name.startswith(self.prefix) or msg.level < self.WARN:
            return
        key = re.sub(r'\d+(\.\d+)?', '#', f'{msg.name}:{msg.msg}')[:120]
        if key in self._seen:
            return
        self._seen.add(key)
        name = msg.name[len(self.prefix):]
        first = msg.msg.strip().splitlines()[0] if msg.msg.strip() else ''
        line = f'{"ERROR" if msg.level >= self.ERROR else "WARN"} [{name}] {first}'
        (self.errors if msg.level >= self.ERROR else self.warnings).append(line)
        if msg.level >= self.ERROR or not self.quiet:
            print(f'[vs-ros] {line}', file=sys.stderr, flush=True)


def run_scenario(config: str | Path, timeout: float = 120.0, log_dir: Path | None = None,
                 quiet: bool = False, record: str | None = None,
                 single_process: bool = False, namespace: str | None = None) -> RunOutcome:
    """
    Run the four nodes on ``config`` until the camera reaches the desired pose.

    Every node runs under ``namespace`` (default: a new one per run, printed),
    so two runs on one host never steer each other's robot.  Ctrl-C stops the
    nodes and raises ``KeyboardInterrupt`` once they are gone.
    """
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import JointState
    from rcl_interfaces.msg import Log
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from .ros.conversions import msg_to_pose
    from .ros.qos import keep_last, RELIABLE, STATUS_IN

    params = load_scenario(config)  # validate before starting anything
    ns = check_namespace(namespace) if namespace else unique_namespace()
    oTc_star = inv(pose_param(params['controller']['desired_pose']))
    dof = _controlled_dof(params)
    tmp = Path(tempfile.mkdtemp(prefix='vs_ros_run_'))
    # the first frame waits for its listeners: the extractor (image, camera_info) and this
    # monitor (pose), and the recorder's subscriptions with --record, so that a recording
    # starts at iteration 0 even when discovery takes seconds
    listeners = max(params['sim_robot']['wait_for_subscribers'], 2 if record else 1)
    # ... and this very monitor on camera/pose: with true depths spherical_features
    # subscribes to it too, and would count as its one listener (the progress lines then
    # began seconds late, the first one after a burst of queued poses)
    params_file = namespaced_parameter_file(
        config, ns, tmp, {'sim_robot': {'wait_for_subscribers': listeners,
                                        'wait_for_node': MONITOR_NODE}})
    node_logs = log_dir if log_dir is not None else tmp / 'logs'   # kept only when asked
    procs = NodeProcesses(ns)
    # no rclpy signal handler: Ctrl-C is a KeyboardInterrupt here, the nodes are stopped
    # in order and the context shut down after them (no ExternalShutdownException)
    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    # SIGINT / SIGTERM: a KeyboardInterrupt here, even when started with SIGINT ignored (a
    # background job of a script); the handlers in force before come back at the end
    global _interrupted
    _interrupted = None
    old_handlers = {sig: signal.signal(sig, _interrupt)
                    for sig in (signal.SIGINT, signal.SIGTERM)}
    node = rclpy.create_node(MONITOR_NODE, namespace=ns)
    print(f'[vs-ros] namespace {ns}: nodes {", ".join(f"{ns}/{n}" for n in NODES)}',
          flush=True)
    state = {'pose': None, 'status': None, 'err': float('nan'), 'frames': 0, 'commands': None,
             'iterations': None, 'reason': '', 'first_frame': None}
    frame_times: deque = deque()
    messages = NodeMessages(ns, quiet)

    def on_pose(msg):
        state['pose'] = msg_to_pose(msg)
        state['frames'] += 1
        now = time.monotonic()
        if state['first_frame'] is None:
            state['first_frame'] = now
        frame_times.append(now)
        while frame_times and frame_times[0] < now - RATE_WINDOW:
            frame_times.popleft()

    def on_status(msg):
        if msg.status:
            vals = {kv.key: kv.value for kv in msg.status[0].values}
            state['status'] = vals.get('status')
            state['err'] = float(vals.get('error_norm', 'nan'))
            state['reason'] = msg.status[0].message
            if 'commands' in vals:
                state['commands'] = int(vals['commands'] or 0)
            # the controller's own count of the motions until it first converged: exact
            # even when this monitor falls behind, and not inflated by the steps the loop
            # runs between convergence and this monitor noticing it
            if 'iterations' in vals:
                state['iterations'] = int(vals['iterations'] or 0)

    node.create_subscription(PoseStamped, 'camera/pose', on_pose, RELIABLE)
    arm_watch = ArmWatch.for_params(params)
    if arm_watch is not None:
        node.create_subscription(JointState, 'joint_states', arm_watch.on_joint_states,
                                 RELIABLE)
    node.create_subscription(DiagnosticArray, 'status', on_status, STATUS_IN)   # latest too
    rosout_qos = keep_last(1000, latched=True)
    node.create_subscription(Log, '/rosout', messages.on_log, rosout_qos)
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
    outcome = RunOutcome(False, 0, float('nan'), float('nan'), 'timeout', dof, None, ns)

    def result(converged: bool, reason: str, t_err, r_err) -> RunOutcome:
        ctrl = (dof.error(state['pose'], oTc_star) if state['pose'] is not None
                else None)
        return RunOutcome(converged, state['iterations'] or state['commands'] or 0, t_err,
                          r_err, reason, dof, ctrl, ns,
                          arm_watch.summary() if arm_watch is not None else '')

    try:
        order = (('compose',) if single_process else
                 ('controller', 'spherical_features', 'feature_extractor', 'sim_robot'))
        for n in order:
            if n == 'sim_robot' and recorder is not None:
                # the loop starts with the first frame and can be over in a second: let
                # the recorder discover the other nodes' publishers first (it then only
                # has to discover the simulator's, as the extractor does)
                _wait_for_publishers(executor, node, _NODE_TOPICS, 20.0)
            if n == 'sim_robot' and recorder is None:
                # the progress lines read the controller's status: a fast loop converged
                # before it was discovered (~2.5 s at worst here) printed "waiting for the
                # controller" while the robot moved, and never "running"
                _wait_for_publishers(executor, node, ('status',), 20.0)
            if n == 'sim_robot' and params['feature_extractor']['tracker.command_dt'] != 0:
                # the extractor predicts each frame from the command before it: let the
                # controller's cmd_twist and the extractor's subscription be discovered
                # before the first frame (a missed command costs a re-identification)
                _wait_for_publishers(executor, node, ('cmd_twist',), 20.0)
                subs = 2 if recorder is not None else 1     # the extractor (+ the recorder)
                _wait_until(executor, lambda: node.count_subscribers('cmd_twist') >= subs, 20.0)
            procs.start(n, params_file, node_logs)
        t0 = time.monotonic()
        last_print = 0.0
        while time.monotonic() - t0 < timeout:
            _spin_once(executor)
            dead = procs.dead()
            if dead:
                outcome.reason = f'node(s) exited: {", ".join(dead)}'
                for n in dead:      # why: the end of its output (a traceback, an error)
                    tail = _log_tail(node_logs / f'{n}.log')
                    print(f'[vs-ros] {n} exited (status {procs.procs[n].returncode}):\n'
                          + tail, file=sys.stderr, flush=True)
                    if tail:
                        outcome.reason += f'; {n}: {tail.splitlines()[-1].strip()}'
                if messages.errors:
                    outcome.reason += f'; last error: {messages.errors[-1]}'
                break
            if state['pose'] is None:
                continue
            t_err, r_err = pose_error(state['pose'], oTc_star)
            outcome = result(False, 'running', t_err, r_err)
            now = time.monotonic()
            if not quiet and now - last_print > 1.0:
                last_print = now
                print(_progress_line(now - t0, state, t_err, r_err, frame_times, now,
                                     state['first_frame']), flush=True)
            # features that fix the whole pose (rank 6) must bring the camera to the desired
            # pose; fewer (a sphere's 3) only what they see: the controlled part of the error
            ct, cr = (t_err, r_err) if dof.full else dof.error(state['pose'], oTc_star)
            at_goal = ct < TRANSLATION_TOL and cr < ROTATION_TOL
            if state['status'] == 'converged' and at_goal:
                outcome = result(True, 'converged', t_err, r_err)
                break
        else:
            outcome.reason = f'no convergence within {timeout:g} s'
            if state['status'] not in (None, 'running', 'converged') and state['reason']:
                outcome.reason += f'; controller: {state["status"]}: {state["reason"]}'
            if messages.errors:
                outcome.reason += f'; last error: {messages.errors[-1]}'
            elif messages.warnings:     # the cause is often upstream (extractor, features)
                outcome.reason += f'; last warning: {messages.warnings[-1]}'
    finally:
        for sig in old_handlers:      # a second Ctrl-C: still clean up
            signal.signal(sig, signal.SIG_IGN)
        try:
            procs.stop_all()
            if recorder is not None:
                from .bag.topics import RESULT_KEY
                recorder.set_custom_data(RESULT_KEY, outcome.summary())
                recorder.close()
            node.destroy_node()
            rclpy.try_shutdown()
            shutil.rmtree(tmp, ignore_errors=True)
        finally:
            for sig, old in old_handlers.items():
                signal.signal(sig, old)
    return outcome


def _controlled_dof(params) -> ControlledDof:
    """Return what the scenario's features control at the desired pose."""
    from .core.loop.scenario import desired_interaction
    try:
        return controlled_dof(desired_interaction(params), params['controller']['dof'])
    except Exception:  # noqa: BLE001 - reporting only: assume every DOF
        return controlled_dof(np.eye(6))


#: the signal :func:`_interrupt` received (None: none yet)
_interrupted: signal.Signals | None = None


def _interrupt(signum, frame):
    """SIGINT / SIGTERM handler of :func:`run_scenario`: stop as Ctrl-C does."""
    global _interrupted
    _interrupted = signal.Signals(signum)
    raise KeyboardInterrupt(_interrupted.name)


def _spin_once(executor, timeout: float = 0.05) -> None:
    """
    Spin ``executor`` once; an interrupt that lands inside rclpy still stops as Ctrl-C does.

    A ``KeyboardInterrupt`` raised by :func:`_interrupt` while rclpy's C++ layer is converting
    a message (``take_message``) comes out as pybind11's ``RuntimeError: Unable to convert
    call argument …`` (seen in CI on a Ctrl-C mid-run): with a signal received, that error is
    the interrupt.
    """
    try:
        executor.spin_once(timeout_sec=timeout)
    except RuntimeError:
        if _interrupted is not None:
            raise KeyboardInterrupt(_interrupted.name) from None
        raise


def _log_tail(path: Path, lines: int = 12) -> str:
    """Return the last ``lines`` lines of a node's log ('' when there is none)."""
    try:
        text = path.read_text(encoding='utf-8', errors='replace')
    except OSError:
        return ''
    return '\n'.join(text.rstrip().splitlines()[-lines:])


def _progress_line(t: float, state: dict, t_err: float, r_err: float, frame_times, now,
                   first_frame: float | None = None) -> str:
    """
    One progress line: the controller's commands, status and error, frames/s.

    frames/s: the frames of the last :data:`RATE_WINDOW` s over that window: one
    slow lockstep frame in the window reads 0.5 frames/s, not 0; no frame in the
    window reads 0.  While the first frame is younger than the window: the rate
    of the intervals between the frames seen (one frame alone: at most 1).
    """
    window = [f for f in frame_times if f > now - RATE_WINDOW]
    since = RATE_WINDOW if first_frame is None else now - first_frame
    if since >= RATE_WINDOW:
        rate = len(window) / RATE_WINDOW
    elif len(window) >= 2 and window[-1] > window[0] and now - window[-1] < 1.0:
        # starting: the intervals between the frames seen so far (a frame that has just
        # arrived over its own arrival time would read thousands of frames/s)
        rate = (len(window) - 1) / (window[-1] - window[0])
    else:
        rate = len(window) / max(since, 1.0)
    status = state['status'] or 'waiting for the controller'
    err = f'|e|={state["err"]:.3e}' if np.isfinite(state['err']) else '|e|=–'
    cmds = '–' if state['commands'] is None else str(state['commands'])
    return (f'[vs-ros] t={t:5.1f}s {status} commands={cmds:>5} {err} pose error '
            f'{t_err * 1e3:8.3f} mm {np.rad2deg(r_err):7.3f} deg  {rate:6.1f} frames/s')
