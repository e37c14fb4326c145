"""
``sim_robot`` node: a kinematic camera robot that renders what it sees.

Publishes ``camera/image_raw`` (mono8) and ``camera/camera_info``
(sensor-data QoS) and the ground-truth ``camera/pose``
(``geometry_msgs/PoseStamped``, the camera optical frame in the world/target
frame), all with the same stamp; subscribes ``cmd_twist`` (TwistStamped in the
camera optical frame, or plain Twist).

Modes: ``lockstep`` integrates each command answering the current frame over
``dt`` simulated seconds and renders the next frame at once (deterministic,
as fast as the loop).  When no answer comes within ``0.9/rate_hz`` the image
is re-sent as it was, same stamp, at intervals that double: a lost image is
replaced, an answer that is merely late still matches the frame it answers
(the extractor ignores a copy it already answered), so no step is lost
whatever a stage's processing time.  After :data:`RESTAMP_AFTER` s (or three
times the slowest answer so far, if longer) without an answer the same frame
goes out with a new stamp (an answer lost further down,
e.g. before discovery finished, is then computed again); an answer to any
stamp of the current frame is obeyed, once;
``realtime`` renders at ``rate_hz`` and integrates the latest command over the
elapsed wall time × ``time_scale``.  A command older than ``cmd_timeout``
counts as zero velocity: the robot stops when its command stream stops.
With ``wait_for_subscribers`` = n > 0 the first frame waits until the image,
camera_info and pose topics (and an arm's joint_states) each have n matched
subscriptions (a recorder
then records the run from its first frame), ``cmd_twist`` a matched
publisher (the first command is not lost) and, when ``wait_for_node`` names
one, that node a subscription on the pose (``vs-ros run``'s monitor).

One robot obeys one controller: while ``cmd_twist`` has more than one
publisher (and ``allow_multiple_publishers`` is false) every command is
ignored (realtime: zero velocity; lockstep: the frame waits), an error naming
the publishers is logged and published on ``~/status``
(``diagnostic_msgs/DiagnosticArray``, level ERROR; OK once resolved).

Arm (``robot.type: arm``): the robot obeys joint velocities on
``joint_commands`` (``sensor_msgs/JointState`` velocities by joint name, stamped
with the frame they answer; the controller's arm output) instead of
``cmd_twist``, with the same lockstep and realtime rules, and publishes
``joint_states`` (positions and the applied velocities, the frame's stamp)
with every frame; a joint that reaches a limit stops there and a warning names
it.  ``arm/markers`` (MarkerArray: the links and joints, a joint on its limit
red) goes with the frustum.

For RViz (all in ``frames.world``, the target's frame): ``target/markers``
(``visualization_msgs/MarkerArray`` of the target model and the camera
frustum at the desired pose, transient local: published once, a late RViz
still gets it), and, at most ``rviz.rate_hz``
times per second of image time and only while subscribed, ``camera/frustum``
(MarkerArray, the camera's field of view at its pose) and ``camera/path``
(``nav_msgs/Path``: a pose per frame that moved the camera more than
``rviz.path_min_step``, the last ``rviz.path_length``).

Idle (issue 32, docs/PERFORMANCE.md §8): while commanded a zero twist (a
converged controller holding still, or features lost) the pose cannot change,
so frames go out at ``idle_rate_hz`` -- lockstep: the next frame one idle period
after the zero answer; realtime: instead of ``rate_hz`` -- and a non-zero
answer restores the full rate; a live parameter change sends the next frame at once.
"""

from __future__ import annotations

import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Path
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image, JointState
from visualization_msgs.msg import MarkerArray

from .runtime import (main_for, TOPIC_CAMERA_INFO, TOPIC_CMD, TOPIC_IMAGE, TOPIC_JOINT_COMMANDS,
                      TOPIC_JOINT_STATES, TOPIC_POSE)
from ..core.arm.markers import arm_markers
from ..core.kinds import target_markers
from ..core.scenarios.schema import node_schema
from ..core.scenarios.typed import RenderConfig, RobotConfig
from ..core.sim.markers import DESIRED_FRUSTUM_RGBA, frustum_marker
from ..core.stages.simulation import SimulationStage
from ..core.vision.overlay_feed import RateLimit
from ..ros.authority import SinglePublisher
from ..ros.camera_info import camera_info_from_model
from ..ros.conversions import msg_to_twist, numpy_to_image, pose_to_msg, stamp_to_sec
from ..ros.markers import CameraPath, specs_to_array
from ..ros.params import DeclaredParameters
from ..ros.qos import LATCHED, LATEST, RELIABLE, RELIABLE_OUT, SENSOR

#: RViz topics (relative, like the loop's)
TOPIC_TARGET_MARKERS = 'target/markers'
TOPIC_FRUSTUM = 'camera/frustum'
TOPIC_PATH = 'camera/path'
TOPIC_ARM_MARKERS = 'arm/markers'


#: an unanswered lockstep frame is re-stamped (all stages compute it again) after this (s)
RESTAMP_AFTER = 1.0


class SimRobotNode(Node):
    """Thin ROS shell around :class:`SimulationStage`."""

    def __init__(self, **kwargs):
        super().__init__('sim_robot', **kwargs)
        self.params = DeclaredParameters(self, node_schema('sim_robot'),
                                         on_change=self._on_params)
        p = self.params
        self.stage = SimulationStage.from_params(p.values)
        # what the other nodes are told: the estimated camera (camera_info.error applied)
        self.camera_info = camera_info_from_model(self.stage.camera_estimate,
                                                  p['frames.camera'])
        self.pub_image = self.create_publisher(Image, TOPIC_IMAGE, SENSOR)
        self.pub_info = self.create_publisher(CameraInfo, TOPIC_CAMERA_INFO, SENSOR)
        self.pub_pose = self.create_publisher(PoseStamped, TOPIC_POSE, RELIABLE_OUT)
        stamped = p['cmd_type'] == 'twist_stamped'
        self.arm = self.stage.robot if self.stage.arm is not None else None
        self.cmd_topic = TOPIC_CMD if self.arm is None else TOPIC_JOINT_COMMANDS
        if self.arm is None:
            self.sub_cmd = self.create_subscription(TwistStamped if stamped else Twist,
                                                    TOPIC_CMD, self._on_cmd, LATEST)
        else:
            self.sub_cmd = self.create_subscription(JointState, TOPIC_JOINT_COMMANDS,
                                                    self._on_cmd, LATEST)
            self.pub_joints = self.create_publisher(JointState, TOPIC_JOINT_STATES,
                                                    RELIABLE_OUT)
            self._hits_reported = 0
        self._lockstep = p['mode'] == 'lockstep'
        self._frame_stamp = None      # builtin_interfaces/Time of the current frame
        self._frame_wall = 0.0        # when its image was last sent
        self._stamp_wall = 0.0        # when it got its newest stamp
        self._frame_stamps: set = set()   # (sec, nanosec) of every stamp of the current frame
        self._frame_born = 0.0        # when the current frame was rendered
        self._slowest_answer = 0.0    # longest render-to-command time seen (s)
        self._frame_msgs = None       # the current frame's (image, camera_info, pose)
        self._resend_after = 0.0      # seconds since the last send before the next re-send
        self._cmd = np.zeros(6 if self.arm is None else self.arm.arm.n)
        self._cmd_wall = -np.inf
        self._last_tick = time.monotonic()
        self.commanders = SinglePublisher(self, self.cmd_topic)
        self.pub_status = self.create_publisher(DiagnosticArray, '~/status', RELIABLE_OUT)
        self.conflict: str | None = None      # the error while cmd_twist has several publishers
        self._conflict_logged = 0.0
        self._refused = False     # lockstep: the current frame's answer was not obeyed
        # idling (a zero twist: the pose cannot change): lockstep, when the next frame is due
        self._idle_until: float | None = None
        self.idle_frames = 0      # frames sent as idle heartbeats
        #: a non-zero command was obeyed: before the first motion the zeros are start-up
        #: (the controller waiting for its first features), not a loop holding still
        self._moved = False
        self.frames = 0
        self._timer = self.create_timer(1.0 / p['rate_hz'], self._on_timer)
        self._init_rviz()
        self.get_logger().info(f'sim_robot ready: {self.stage.camera!r}, mode={p["mode"]}')

    def _init_rviz(self) -> None:
        p = self.params
        world = p['frames.world']
        self.pub_markers = self.create_publisher(MarkerArray, TOPIC_TARGET_MARKERS, LATCHED)
        try:
            specs = target_markers(self.stage.target)
        except ValueError as exc:
            self.get_logger().warning(f'no target markers: {exc}')
            specs = []
        # where the camera should end: the frustum at the desired pose
        specs.append(frustum_marker(self.stage.camera, self.stage.oTc_desired,
                                    p['rviz.frustum_depth'], 'desired_camera',
                                    DESIRED_FRUSTUM_RGBA))
        self.pub_markers.publish(specs_to_array(specs, world, self.get_clock().now().to_msg(),
                                                clear=True))
        self.pub_frustum = self.create_publisher(MarkerArray, TOPIC_FRUSTUM, RELIABLE)
        self.pub_path = self.create_publisher(Path, TOPIC_PATH, RELIABLE)
        self.pub_arm_markers = (self.create_publisher(MarkerArray, TOPIC_ARM_MARKERS, RELIABLE)
                                if self.arm is not None else None)
        self.path = CameraPath(world, p['rviz.path_length'], p['rviz.path_min_step'])
        self._rviz_rate = RateLimit(p['rviz.rate_hz'])

    def _publish_rviz(self, pose: PoseStamped) -> None:
        """Record the frame's pose; publish the path and the frustum when due and listened to."""
        self.path.append(pose)
        if self._rviz_rate.rate_hz <= 0:
            return
        want_path = self.pub_path.get_subscription_count() > 0
        want_frustum = self.pub_frustum.get_subscription_count() > 0
        want_arm = (self.pub_arm_markers is not None
                    and self.pub_arm_markers.get_subscription_count() > 0)
        if not (want_path or want_frustum or want_arm) or not self._rviz_rate.due(
                stamp_to_sec(pose.header.stamp)):
            return
        if want_path:
            self.pub_path.publish(self.path.msg())
        if want_frustum:
            spec = frustum_marker(self.stage.camera, self.stage.pose,
                                  self.params['rviz.frustum_depth'])
            self.pub_frustum.publish(specs_to_array([spec], self.params['frames.world'],
                                                    pose.header.stamp))
        if want_arm:
            self.pub_arm_markers.publish(specs_to_array(
                arm_markers(self.arm), self.params['frames.world'], pose.header.stamp))

    def _on_params(self, changed: dict) -> None:
        p = self.params
        if 'rviz.rate_hz' in changed:
            self._rviz_rate.configure(p['rviz.rate_hz'])
        if 'rviz.path_length' in changed:
            self.path.resize(p['rviz.path_length'])
        if 'rviz.path_min_step' in changed:
            self.path.min_step = p['rviz.path_min_step']
        if self._idle_until is not None:
            self._idle_until = 0.0      # a live change: the next frame at once, not at idle pace
        if 'rate_hz' in changed:
            self._timer.cancel()
            self._timer = self.create_timer(1.0 / p['rate_hz'], self._on_timer)
        if {'render.noise_sigma', 'limits.max_linear', 'limits.max_angular'} & set(changed):
            # through the typed parts, the one validation path (the stage adds the noise)
            self.stage.configure(RenderConfig.from_params(p.values),
                                 RobotConfig.from_params(p.values))

    # ---------------------------------------------------------------- frames
    def publish_frame(self) -> None:
        """Render the current pose and publish image, camera_info and pose (one stamp)."""
        img = self.stage.render()
        msg = numpy_to_image(img, 'mono8')
        msg.header.frame_id = self.params['frames.camera']
        pose = pose_to_msg(self.stage.pose)
        pose.header.frame_id = self.params['frames.world']
        # stamped once rendered, like a camera driver stamping a finished exposure: the
        # stamp-to-command latency then measures the pipeline, not the renderer; the image
        # goes first (the extractor pairs it with the camera_info of its stamp, and the
        # pose reaches the other nodes long before the features made from the image)
        stamp = self.get_clock().now().to_msg()
        msg.header.stamp = stamp
        self.camera_info.header.stamp = stamp
        pose.header.stamp = stamp
        self._frame_msgs = (msg, self.camera_info, pose)
        self._frame_stamps = set()
        self._frame_born = time.monotonic()
        self._stamp_frame(stamp)
        self.frames += 1
        self._publish_rviz(pose)

    def _stamp_frame(self, stamp) -> None:
        """Give the current frame ``stamp`` (one more accepted answer) and send it."""
        image, info, pose = self._frame_msgs
        image.header.stamp = info.header.stamp = pose.header.stamp = stamp
        self._frame_stamp = stamp
        self._frame_stamps.add((stamp.sec, stamp.nanosec))
        self._stamp_wall = time.monotonic()
        self._resend_after = 0.9 / self.params['rate_hz']
        if self.arm is not None:    # the joints of this frame, before its image is answered
            self._publish_joints(stamp)
        self._send_frame()
        self.pub_pose.publish(pose)

    def _publish_joints(self, stamp) -> None:
        js = JointState()
        js.header.stamp = stamp
        js.name = list(self.arm.arm.joint_names)
        js.position = [float(x) for x in self.arm.q]
        js.velocity = [float(x) for x in self.arm.qdot]
        self.pub_joints.publish(js)
        hits = self.arm.limit_hits
        if len(hits) > self._hits_reported:
            names = self.arm.arm.joint_names
            new = {(names[j], side) for _, j, side in hits[self._hits_reported:]}
            self.get_logger().warning('joint limit reached: ' + ', '.join(
                f'{n} ({side})' for n, side in sorted(new)), throttle_duration_sec=2.0)
            self._hits_reported = len(hits)

    def _command_from(self, msg) -> np.ndarray:
        """Return the command of a message: a twist, or the arm's joint velocities."""
        if self.arm is None:
            return msg_to_twist(msg)
        names = self.arm.arm.joint_names
        index = {n: i for i, n in enumerate(msg.name)}
        missing = [n for n in names if n not in index]
        if missing or len(msg.velocity) != len(msg.name):
            raise ValueError(f'joint command lacks {", ".join(missing) or "velocities"}')
        return np.array([msg.velocity[index[n]] for n in names], dtype=float)

    def _send_frame(self) -> None:
        """Publish the current image and camera_info (again on a re-send: same stamp)."""
        image, info, _ = self._frame_msgs
        self._frame_wall = time.monotonic()
        self.pub_image.publish(image)
        self.pub_info.publish(info)

    def _check_commanders(self) -> bool:
        """Return True when the command may be obeyed (one publisher, or several allowed)."""
        err = self.commanders.conflict(self.params['allow_multiple_publishers'])
        now = time.monotonic()
        if err != self.conflict or (err and now - self._conflict_logged > 5.0):
            if err:
                self.get_logger().error(err)
                self._conflict_logged = now
            elif self.conflict:
                self.get_logger().info(f'one publisher on {self.cmd_topic} again: obeying it')
            self._publish_status(err)
        self.conflict = err
        return err is None

    def _publish_status(self, err: str | None) -> None:
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        st = DiagnosticStatus(name='vs_ros/sim_robot', hardware_id='sim_robot')
        st.level = DiagnosticStatus.ERROR if err else DiagnosticStatus.OK
        st.message = err or f'one publisher on {self.cmd_topic}'
        arr.status = [st]
        self.pub_status.publish(arr)

    def _on_cmd(self, msg) -> None:
        if not self._check_commanders():
            self._refused = True    # several controllers: obey none
            return
        try:
            twist = self._command_from(msg)
            if not np.isfinite(twist).all():
                raise ValueError('command contains NaN or inf')
        except ValueError as exc:
            self.get_logger().warning(f'ignoring command: {exc}', throttle_duration_sec=5.0)
            return
        self._moved = self._moved or bool(twist.any())
        if self._lockstep:
            key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
            stale = self._frame_stamp is None or key not in self._frame_stamps
            if isinstance(msg, (TwistStamped, JointState)) and stale:
                return  # answers an older frame (or a watchdog zero): not this step
            if self.frames > 1 and len(self._frame_stamps) == 1:   # not start-up, not lost
                self._slowest_answer = max(self._slowest_answer,
                                           time.monotonic() - self._frame_born)
            self.stage.step(twist, self.params['dt'])
            if self._idles(twist):
                # the pose did not change: the next frame at the idle heartbeat (the answer
                # to it may be a motion again: the goal, a parameter or the scene changed)
                self._frame_stamps = set()      # answered: a late copy is not obeyed again
                if self._idle_until is None:    # (more zeros, e.g. unstamped: not postponed)
                    self._idle_until = time.monotonic() + 1.0 / self.params['idle_rate_hz']
                return
            self._idle_until = None
            self.publish_frame()
            return
        self._cmd = twist
        self._cmd_wall = time.monotonic()

    def _idles(self, twist: np.ndarray) -> bool:
        """Return True when ``twist`` holds the camera still after a motion, and idling is on."""
        return (self.params['idle_rate_hz'] > 0 and self.frames > 0 and self._moved
                and not twist.any())

    def _listened_to(self) -> bool:
        """Return True once every frame topic has ``wait_for_subscribers`` subscriptions."""
        need = self.params['wait_for_subscribers']
        if self.frames or need <= 0:
            return True
        have = {t: pub.get_subscription_count() for t, pub in (
            (TOPIC_IMAGE, self.pub_image), (TOPIC_CAMERA_INFO, self.pub_info),
            (TOPIC_POSE, self.pub_pose))}
        if self.arm is not None:    # the controller needs the joints of the first frame too
            have[TOPIC_JOINT_STATES] = self.pub_joints.get_subscription_count()
        # and someone to answer: a command sent before its publisher is matched is lost, and
        # the frame it answers then waits a whole re-stamp (the controller's watchdog fires)
        commanders = self.sub_cmd.get_publisher_count()
        # and that node's own subscription to the pose, when one is named (another node's may
        # be what the count above saw)
        watcher = self.params['wait_for_node']
        watched = 1 if not watcher else sum(
            i.node_name == watcher and i.node_namespace == self.get_namespace()
            for i in self.get_subscriptions_info_by_topic(self.pub_pose.topic_name))
        if min(have.values()) >= need and commanders >= 1 and watched >= 1:
            self.get_logger().info(f'first frame: {need} subscriber(s) on every frame topic, '
                                   f'{commanders} publisher(s) on {self.cmd_topic}')
            return True
        self.get_logger().info(
            f'waiting for {need} subscriber(s) and a {self.cmd_topic} publisher before the '
            'first '
            'frame: ' + ', '.join(f'{t} {n}' for t, n in have.items())
            + f', {self.cmd_topic} {commanders}'
            + (f', {TOPIC_POSE} by {watcher} {watched}' if watcher else ''),
            throttle_duration_sec=5.0)
        return False

    def _on_timer(self) -> None:
        now = time.monotonic()
        if not self._listened_to():
            self._last_tick = now
            return
        if self._lockstep:
            if self._idle_until is not None:
                if now >= self._idle_until:
                    self._idle_until = None
                    self.idle_frames += 1
                    self.publish_frame()    # the heartbeat: the same pose, a new stamp
                return
            if self._frame_stamp is None:
                self.publish_frame()    # the first frame
            elif self._refused:         # several controllers: wait until one is left
                if self._check_commanders():
                    self._refused = False   # a new stamp restarts the loop
                    self._stamp_frame(self.get_clock().now().to_msg())
            elif now - self._stamp_wall >= max(RESTAMP_AFTER, 3.0 * self._slowest_answer):
                # no answer for long: maybe lost after the extractor; compute it again
                self._stamp_frame(self.get_clock().now().to_msg())
            elif now - self._frame_wall >= self._resend_after:
                # no answer yet: the same frame again (lost, or a stage is slow), backing off
                self._send_frame()
                self._resend_after *= 2.0
            return
        dt = (now - self._last_tick) * self.params['time_scale']
        self._last_tick = now
        fresh = now - self._cmd_wall <= self.params['cmd_timeout']
        twist = (self._cmd if fresh and self._check_commanders()
                 else np.zeros_like(self._cmd))
        if self.frames:
            self.stage.step(twist, dt)
        # the last command holds the camera still (a stale one too: the pose cannot change):
        # one frame per idle period instead of rate_hz
        if self._idles(self._cmd) and self._cmd_wall > -np.inf:
            if now - self._frame_wall < 1.0 / self.params['idle_rate_hz']:
                return
            self.idle_frames += 1
        self.publish_frame()


def main(args=None) -> int:
    """Entry point of ``ros2 run vs_ros sim_robot``."""
    return main_for(SimRobotNode, args=args)


if __name__ == '__main__':
    raise SystemExit(main())
