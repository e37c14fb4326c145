"""
``jplus_learner`` node: learn J⊕ on the robot around the current (taught) pose.

A thin shell around :class:`vs_ros.core.learning.on_robot.OnRobotLearner`.
Run it *instead of* the controller (or with the controller in ``dry_run``):
it commands ``cmd_twist`` itself.

Subscribes ``features`` (JointState from ``spherical_features``),
``features/desired`` (only for the angular flags of the components) and,
with ``learn.odometry: pose``, ``camera/pose`` (PoseStamped ``oTc``, e.g. the
simulator's).  Publishes ``cmd_twist`` (TwistStamped stamped like the
features it answers, in their frame, or Twist) and ``~/status``
(DiagnosticArray: state, samples, rank, condition number, output file;
latched, i.e. transient local, and the final status -- done, aborted or
failed -- repeated every ``STATUS_REPEAT_S``, so a monitor that joins late
still sees how the learning ended).
Services: ``~/start`` (when ``learn.autostart`` is false) and ``~/abort``
(std_srvs/Trigger).

Learning begins at the first valid features once ``cmd_twist`` has a matched
subscriber (the robot) and, with pose odometry, ``camera/pose`` a matched
publisher, so no displacement is commanded into the void.
Safety: lost features, no features for ``learn.feature_timeout``, or a
displacement beyond the bound stop the learning at once with a zero twist;
after the end (done or aborted) every frame is answered with a zero twist.
On success J⊕ is saved to ``learn.output`` (``.npz``, the controller's
``jplus.file``) and rank / conditioning are logged and reported.
"""

from __future__ import annotations

from collections import OrderedDict
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from .runtime import main_for, TOPIC_CMD, TOPIC_DESIRED, TOPIC_FEATURES, TOPIC_POSE
from ..core.learning.on_robot import (CommandedOdometry, conditioning, LearnConfig, LearnState,
                                      OnRobotLearner)
from ..core.scenarios.schema import node_schema
from ..ros.conversions import msg_to_features, msg_to_pose, stamp_to_sec, twist_to_msg
from ..ros.params import DeclaredParameters
from ..ros.qos import LATCHED, RELIABLE, RELIABLE_OUT

#: period (s) of the repetition of the final status
STATUS_REPEAT_S = 1.0


class JPlusLearnerNode(Node):
    """Commands the learning displacements, records the samples, saves J⊕."""

    def __init__(self, **kwargs):
        super().__init__('jplus_learner', **kwargs)
        self.params = DeclaredParameters(self, node_schema('jplus_learner'))
        p = self.params
        cfg = LearnConfig(n_samples=p['learn.samples'], max_translation=p['learn.max_translation'],
                          max_rotation=p['learn.max_rotation'], seed=p['learn.seed'],
                          gain=p['learn.gain'], max_linear=p['learn.max_linear'],
                          max_angular=p['learn.max_angular'],
                          position_tolerance=p['learn.position_tolerance'],
                          rotation_tolerance=p['learn.rotation_tolerance'],
                          settle_frames=p['learn.settle_frames'],
                          bound_margin=p['learn.bound_margin'],
                          max_steps_per_target=p['learn.max_steps_per_target'])
        cfg.check()
        self.cfg = cfg
        self.learner: OnRobotLearner | None = None
        self._started = p['learn.autostart']
        self._angular: tuple | None = None
        self._poses: OrderedDict[float, np.ndarray] = OrderedDict()
        self._pending = None                         # features waiting for their pose
        self._commanded = p['learn.odometry'] == 'commanded'
        self.odometry = CommandedOdometry()          # integrated commands (no odometry)
        self._last_stamp: float | None = None
        self._last_features = None                   # monotonic time of the last features
        self._reported = False
        self._final: tuple | None = None             # (state, reason, extra) once finished
        self._final_wall = 0.0
        self.result = None
        self._stamped = p['cmd_type'] == 'twist_stamped'
        self.pub_cmd = self.create_publisher(TwistStamped if self._stamped else Twist, TOPIC_CMD,
                                             RELIABLE_OUT)
        self.pub_status = self.create_publisher(DiagnosticArray, '~/status', LATCHED)
        self.create_subscription(JointState, TOPIC_FEATURES, self._on_features, RELIABLE)
        self.create_subscription(JointState, TOPIC_DESIRED, self._on_desired, LATCHED)
        if not self._commanded:
            self.sub_pose = self.create_subscription(PoseStamped, TOPIC_POSE, self._on_pose,
                                                     RELIABLE)
        self.create_service(Trigger, '~/start', self._srv_start)
        self.create_service(Trigger, '~/abort', self._srv_abort)
        self.create_timer(0.1, self._watchdog)
        self.get_logger().info(
            f'jplus_learner ready: {cfg.n_samples} displacements within ±{cfg.max_translation} '
            f'm / ±{cfg.max_rotation} rad, odometry={p["learn.odometry"]}')

    # -------------------------------------------------------------- services
    def _srv_start(self, request, response):
        self._started = True
        response.success, response.message = True, 'learning starts at the next valid frame'
        return response

    def _srv_abort(self, request, response):
        if self.learner is not None:
            step = self.learner.abort('aborted on request')
            self._send(step.twist, None)
            self._finish()
        self._started = False
        response.success, response.message = True, 'aborted'
        return response

    # ------------------------------------------------------------- messages
    def _on_desired(self, msg: JointState) -> None:
        labels, _, vel, _ = msg_to_features(msg)
        if vel is not None and vel.size == len(labels):
            self._angular = (labels, vel > 0.5)

    def _on_pose(self, msg: PoseStamped) -> None:
        try:
            self._poses[stamp_to_sec(msg.header.stamp)] = msg_to_pose(msg)
        except ValueError:
            return
        while len(self._poses) > 50:
            self._poses.popitem(last=False)
        pending, self._pending = self._pending, None
        if pending is not None:          # features that were waiting for their pose
            self._on_features(pending)

    def _pose_for(self, stamp: float):
        """Return the odometry of the frame stamped ``stamp`` (None: not arrived yet)."""
        if stamp in self._poses:
            return self._poses[stamp]
        if not self._poses or next(reversed(self._poses)) < stamp:
            return None
        return self._poses[min(self._poses, key=lambda k: abs(k - stamp))]

    def _dt(self, stamp: float) -> float:
        dt = self.params['learn.command_dt']
        if dt > 0:
            return dt
        if self._last_stamp is None or stamp <= self._last_stamp:
            return 0.0
        return stamp - self._last_stamp

    def _on_features(self, msg: JointState) -> None:
        stamp = stamp_to_sec(msg.header.stamp)
        labels, s, _, _ = msg_to_features(msg)
        self._last_features = time.monotonic()
        if not self._started:
            return
        if self.learner is None:
            if s.size == 0 or not np.isfinite(s).all():
                return
            if self.pub_cmd.get_subscription_count() == 0 or (
                    not self._commanded and self.sub_pose.get_publisher_count() == 0):
                # no robot hears cmd_twist yet, or no odometry reaches us (discovery can take
                # seconds): a displacement commanded now would be lost, or wait for a pose
                # that never comes, and the lockstep frame would wait longer than
                # learn.feature_timeout; begin once both are matched
                self.get_logger().info('waiting for a subscriber on cmd_twist (and the '
                                       'odometry) before learning', throttle_duration_sec=5.0)
                return
            angular = None
            if self._angular is not None and tuple(self._angular[0]) == tuple(labels):
                angular = self._angular[1]
            self.learner = OnRobotLearner(self.cfg, labels, angular)
        if self.learner.finished:
            self._send(np.zeros(6), msg.header)
            return
        pose = None if self._commanded else self._pose_for(stamp)
        if pose is None and not self._commanded:     # wait for the odometry of this frame
            self._pending = msg
            return
        dt = self._dt(stamp)
        ok = s.size > 0 and np.isfinite(s).all() and tuple(labels) == self.learner.labels
        if self._commanded:
            # no odometry: the previous command has now been applied for dt (unless this
            # frame repeats the previous one: then it was not)
            pose = self.odometry.frame(s if ok else None, dt)
        self._last_stamp = stamp
        step = self.learner.step(s if ok else None, pose,
                                 dt if dt > 0 else 1.0 / 30.0)
        self._send(step.twist, msg.header)
        self.odometry.commanded(step.twist)
        if self.learner.finished:
            self._finish()
        else:
            self._publish_status(step.state.value, step.reason)

    def _watchdog(self) -> None:
        if self._final is not None:
            if time.monotonic() - self._final_wall >= STATUS_REPEAT_S:
                self._publish_final(*self._final)
            return
        lr = self.learner
        if lr is None or lr.finished or self._last_features is None:
            return
        timeout = self.params['learn.feature_timeout']
        if time.monotonic() - self._last_features > timeout:
            step = lr.abort(f'no features for more than {timeout:g} s')
            self._send(step.twist, None)
            self._finish()

    # ---------------------------------------------------------------- output
    def _send(self, twist: np.ndarray, header) -> None:
        if not self._stamped:
            self.pub_cmd.publish(twist_to_msg(twist, stamped=False))
            return
        msg = twist_to_msg(twist, stamped=True)
        msg.header.stamp = header.stamp if header is not None else \
            self.get_clock().now().to_msg()
        msg.header.frame_id = (header.frame_id if header is not None and header.frame_id
                               else self.params['frames.camera'])
        self.pub_cmd.publish(msg)

    def _finish(self) -> None:
        if self._reported:
            return
        self._reported = True
        lr = self.learner
        extra = {}
        if lr.state is LearnState.DONE:
            try:
                J = lr.result({'odometry': self.params['learn.odometry']})
                path = J.save(self.params['learn.output'])
            except (OSError, ValueError) as exc:
                self.get_logger().error(f'J⊕ not saved: {exc}')
                self._publish_final('failed', str(exc), {})
                return
            self.result = J
            cond = conditioning(J)
            extra = {'rank': str(J.rank), 'condition_number': repr(cond), 'file': str(path)}
            self.get_logger().info(f'J⊕ {J.matrix.shape[0]}×{J.matrix.shape[1]} learned from '
                                   f'{J.n_samples} displacements: rank(Δs) = {J.rank}, '
                                   f'cond(Δs) = {cond:.3g}; saved to {path}')
        else:
            self.get_logger().warning(f'learning aborted ({lr.reason}): zero twist commanded')
        self._publish_final(lr.state.value, lr.reason, extra)

    def _publish_final(self, state: str, reason: str, extra: dict) -> None:
        """Publish the final status, and keep it for the watchdog to repeat."""
        self._final = (state, reason, extra)
        self._final_wall = time.monotonic()
        self._publish_status(state, reason, extra)

    def _publish_status(self, state: str, reason: str, extra: dict | None = None) -> None:
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        st = DiagnosticStatus()
        st.name = 'vs_ros/jplus_learner'
        st.hardware_id = 'visual_servo'
        st.level = DiagnosticStatus.WARN if state in ('aborted', 'failed') else DiagnosticStatus.OK
        st.message = reason or state
        n = len(self.learner.d_params) if self.learner is not None else 0
        st.values = [KeyValue(key='state', value=state), KeyValue(key='samples', value=str(n)),
                     KeyValue(key='target_samples', value=str(self.cfg.n_samples))]
        st.values += [KeyValue(key=k, value=v) for k, v in (extra or {}).items()]
        arr.status = [st]
        self.pub_status.publish(arr)


def main(args=None) -> int:
    """Entry point of ``ros2 run vs_ros jplus_learner``."""
    return main_for(JPlusLearnerNode, args=args)


if __name__ == '__main__':
    raise SystemExit(main())
