"""
``controller`` node: control features → camera twist (wraps :mod:`core.stages.servo`).

Subscribes ``features`` and ``features/desired`` (JointState: labels,
values, ``effort`` = L row-major), publishes ``cmd_twist``
(``geometry_msgs/TwistStamped`` in the camera optical frame, or plain
``Twist``) stamped with the image stamp the features came from, and
``status`` (``diagnostic_msgs/DiagnosticArray``).

Safety: no motion before valid desired and current features; a zero twist
for every lost/invalid sample; a watchdog publishes zero twists while the
last valid features are older than ``feature_timeout``; messages older than
the newest accepted one are dropped (never override newer data).

After convergence (``idle_on_convergence``) the twist is zero until ‖e‖ exceeds
the tolerance again: the robot holds still, the simulator idles, ``commands``
(motions sent) stops growing, and the watchdog allows ``idle_timeout`` between
features.  Before the first valid features a lost sample is reported as
``waiting`` (for :data:`WAITING_GRACE` s), not ``features_lost``.

One robot obeys one controller: while ``features`` has more than one
publisher (``allow_multiple_publishers`` false) every answer is a zero twist
with status ``conflict`` (level ERROR) naming the publishers.  Before the
first motion the controller warns (:data:`LIMITS_CHECK_DELAY` s later, once
discovery had time) when it runs without speed limits and no simulator is in
the graph.

Real robot (docs/REAL_ROBOT.md): ``~/teach`` (std_srvs/Trigger) makes the
current features ``s*`` (taught > ``desired.file`` > the model topic, see
``desired.source``); ``~/save_desired`` writes ``s*`` to ``desired.save_path``
(YAML).  ``dry_run``: the twist goes to ``cmd_twist_dry_run`` and nothing to
``cmd_twist`` (one zero twist there when dry run is switched on).

Arm (``arm.model`` set, :mod:`.arm_output`): every twist is also turned into
joint velocities, published on ``<arm.controller_name>/commands``
(Float64MultiArray, for ros2_control) and ``joint_commands`` (JointState);
the status adds the damping and the joint nearest to its limit.
"""

from __future__ import annotations

import math
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Twist, TwistStamped
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from .arm_output import ArmOutput
from .runtime import (main_for, TOPIC_CMD, TOPIC_DESIRED, TOPIC_FEATURES, TOPIC_STATUS,
                      WarnOnce)
from ..core.control.status import ServoStatus
from ..core.kinds import make_target
from ..core.params import ParameterError
from ..core.scenarios.schema import law_feature_error, node_schema
from ..core.scenarios.typed import FeaturesConfig, LawConfig, TargetConfig
from ..core.stages.control_features import FeatureSample
from ..core.stages.learned import learn_jplus_bank, load_or_learn_jplus
from ..core.stages.servo import servo_options, ServoOutput, ServoStage
from ..core.stages.teach import DesiredSelector, save_desired
from ..ros.authority import SinglePublisher
from ..ros.conversions import msg_to_features, stamp_to_sec, twist_to_msg
from ..ros.params import DeclaredParameters
from ..ros.qos import LATCHED, RELIABLE, RELIABLE_OUT, STATUS_OUT

#: where the twist goes in dry run (same type as ``cmd_twist``)
TOPIC_CMD_DRY_RUN = TOPIC_CMD + '_dry_run'


#: shortest interval between two status messages with the same status (s)
STATUS_PERIOD = 0.1

#: a lost sample before any valid one is reported as ``waiting`` this long after the first (s)
WAITING_GRACE = 2.0

#: the graph is searched for a simulator this long after the first features (s)
LIMITS_CHECK_DELAY = 3.0


_isfinite = math.isfinite


def sample_from_msg(msg: JointState) -> FeatureSample:
    """Decode a control-features message; raises ValueError when malformed."""
    labels, s, vel, eff = msg_to_features(msg)
    if s.size == 0 or len(labels) != s.size:
        raise ValueError(f'{len(labels)} labels for {s.size} values')
    # a NaN or inf makes the sum non-finite; a finite sum proves every entry finite (a sum
    # that overflows is decided by the exact check)
    if not _isfinite(sum(msg.position)) and not np.isfinite(s).all():
        raise ValueError('features lost (non-finite values)')
    if eff is None or eff.size != 6 * s.size:
        raise ValueError(f'interaction matrix has {0 if eff is None else eff.size} entries, '
                         f'expected {6 * s.size}')
    L = eff.reshape(s.size, 6)
    if not _isfinite(sum(msg.effort)) and not np.isfinite(L).all():
        raise ValueError('interaction matrix has non-finite entries')
    angular = None
    if vel is not None:      # desired features: velocity flags the angular components
        if vel.size != s.size:
            raise ValueError(f'angular flags for {vel.size} of {s.size} components')
        angular = vel > 0.5
    return FeatureSample(labels, s.copy(), L.copy(), angular)


class ControllerNode(Node):
    """Thin ROS shell around :class:`ServoStage`."""

    def __init__(self, **kwargs):
        super().__init__('controller', **kwargs)
        self.stage = ServoStage()
        self._jplus_ready = False
        self._bank_ready = False
        self.params = DeclaredParameters(self, node_schema('controller'),
                                         on_change=self._on_params, extra=self._check)
        p = self.params
        self._configure_stage()
        stamped = p['cmd_type'] == 'twist_stamped'
        self._stamped = stamped
        self.pub_cmd = self.create_publisher(TwistStamped if stamped else Twist, TOPIC_CMD,
                                             RELIABLE_OUT)
        self.pub_status = self.create_publisher(DiagnosticArray, TOPIC_STATUS, STATUS_OUT)
        self.pub_dry = self.create_publisher(TwistStamped if stamped else Twist,
                                             TOPIC_CMD_DRY_RUN, RELIABLE_OUT)
        try:
            self.desired_sel = DesiredSelector(p['desired.source'], p['desired.file'])
        except (OSError, ValueError) as exc:
            raise ParameterError(f'controller: cannot load desired features: {exc}') from None
        if self.desired_sel.current is not None:
            self.stage.set_desired(self.desired_sel.current)
            self.get_logger().info(f'desired features loaded from {p["desired.file"]}')
        self._current: tuple | None = None   # (FeatureSample, frame_id, monotonic time)
        self.create_service(Trigger, '~/teach', self._srv_teach)
        self.create_service(Trigger, '~/save_desired', self._srv_save_desired)
        self.create_subscription(JointState, TOPIC_FEATURES, self._on_features, RELIABLE)
        self.create_subscription(JointState, TOPIC_DESIRED, self._on_desired, LATCHED)
        self.feature_sources = SinglePublisher(self, TOPIC_FEATURES)
        self._conflict: str | None = None
        self._conflict_logged = 0.0
        self._limits_checked = False
        self._last_valid = None          # monotonic time of the last valid features
        self._last_stamp = -np.inf       # newest accepted feature stamp (s)
        self._stale_reported = False
        self.holding = False     # converged, commanding a zero twist: the loop idles
        self._first_features = None    # monotonic time of the first features message
        self._warn_once = WarnOnce(self.get_logger())
        self.last_output: ServoOutput | None = None
        self.commands = 0        # non-zero twists sent so far
        self.iterations: int | None = None    # commands sent until the first convergence
        self._last_status: tuple | None = None
        self._last_status_time = -np.inf
        self.arm = ArmOutput(self, p.values) if p['arm.model'] else None
        self.create_timer(1.0 / p['watchdog_rate_hz'], self._watchdog)
        self.get_logger().info(f'controller ready: law={p["law"]} λ={p["lambda"]}'
                               + (f', joints of {p["arm.model"]}' if self.arm else ''))

    # ----------------------------------------------------------------- params
    def _configure_stage(self) -> None:
        # the typed law part, as the engine builds it (one validation path: the specs)
        opts = servo_options(LawConfig.from_params(self.params.values))
        # a converged loop holds still and idles (the core runner stops at its stop rule)
        opts['stop_on_convergence'] = opts['stop_on_convergence'] or bool(
            self.params['idle_on_convergence'])
        self.stage.configure(**opts)

    def _check(self, values: dict) -> str | None:
        """Cross-parameter checks: the law takes the features held; jplus needs a J⊕ (once)."""
        try:
            law = LawConfig.from_params(values)      # the typed parts, as the engine's
        except ValueError as exc:
            return str(exc)
        why = law_feature_error(law.law, labels=self._held_labels())
        if why is not None:
            return why

        def learning_on():
            """Return the target and desired pose a J⊕ is learned on (built when needed)."""
            return (make_target(TargetConfig.from_params(values)),
                    FeaturesConfig.from_params(values).desired_pose)
        if law.law == 'jplus_bank' and not self._bank_ready:
            try:
                bank = learn_jplus_bank(law, *learning_on())
                self.stage.set_learned_bank([j.matrix for j in bank.inverses],
                                            bank.error_scales, bank.inverses[0].feature_labels)
            except ValueError as exc:
                return f'cannot learn the J⊕ bank: {exc}'
            self._bank_ready = True
            self.get_logger().info(f'J⊕ bank of {len(bank.inverses)} learned '
                                   f'(error scales {bank.error_scales.round(4).tolist()})')
        if (law.law == 'jplus' or law.jplus_file) and not self._jplus_ready:
            try:
                J = load_or_learn_jplus(law, *learning_on())
                self.stage.set_learned_inverse(J.matrix, J.feature_labels)
            except (OSError, ValueError) as exc:
                return f'cannot get J⊕: {exc}'
            self._jplus_ready = True
            how = f'loaded from {law.jplus_file}' if law.jplus_file else (
                f'learned from {J.n_samples} perturbations')
            self.get_logger().info(f'J⊕ {J.matrix.shape[0]}×{J.matrix.shape[1]} {how}, '
                                   f'rank(Δs) = {J.rank}')
        try:    # the stage's own rules too (the blend law needs blend_k < 1): reject, not crash
            ServoStage(**servo_options(law))
        except ValueError as exc:
            return str(exc)
        return None

    def _held_labels(self):
        """Return the labels of the desired (else the latest) features, None before any."""
        if getattr(self, 'stage', None) is not None and self.stage.desired is not None:
            return self.stage.desired.labels
        current = getattr(self, '_current', None)
        return None if current is None else current[0].labels

    def _on_params(self, changed: dict) -> None:
        self._configure_stage()
        if self.arm is not None and any(k.startswith('arm.') for k in changed):
            self.arm.configure(self.params.values)
        self.get_logger().info(f'parameters changed: {changed}')
        if changed.get('dry_run') is True:      # stop the robot once, then stay silent
            out = ServoOutput(np.zeros(6), ServoStatus.FEATURES_LOST, float('nan'),
                              float('nan'), 0, 'dry run switched on')
            self._publish(out, None, force_cmd=True)

    # --------------------------------------------------------------- teaching
    def _save_path(self) -> str:
        return self.params['desired.save_path'] or self.params['desired.file']

    def _srv_teach(self, request, response):
        """``~/teach``: the current features (and their L) become s*, L*."""
        cur = self._current
        if cur is None or time.monotonic() - cur[2] > self.params['feature_timeout']:
            response.success = False
            response.message = 'no valid current features to teach'
            return response
        try:
            taught = self.desired_sel.teach(cur[0])
            self.stage.set_desired(taught)
        except ValueError as exc:
            response.success, response.message = False, f'teach failed: {exc}'
            return response
        self._taught_frame = cur[1]
        msg = f'taught s* ({len(taught.labels)} components)'
        if self.params['desired.save_path']:
            try:
                written = save_desired(self.params['desired.save_path'], taught, cur[1])
                msg += f', saved to {written}'
            except OSError as exc:
                msg += f', NOT saved: {exc}'
        self.get_logger().info(msg)
        response.success, response.message = True, msg
        return response

    def _srv_save_desired(self, request, response):
        """``~/save_desired``: write the s* in force to ``desired.save_path``."""
        path = self._save_path()
        d = self.stage.desired
        if not path or d is None:
            response.success = False
            response.message = 'no desired.save_path set' if not path else 'no s* to save'
            return response
        try:
            written = save_desired(path, d, getattr(self, '_taught_frame', ''),
                                   self.desired_sel.origin or '')
        except OSError as exc:
            response.success, response.message = False, f'cannot save: {exc}'
            return response
        response.success, response.message = True, f'saved s* to {written}'
        return response

    # --------------------------------------------------------------- messages

    def _on_desired(self, msg: JointState) -> None:
        try:
            sample = sample_from_msg(msg)
            if not self.desired_sel.offer_model(sample):
                self._warn_once('desired:ignored', 'features/desired ignored: s* comes from '
                                f'{self.desired_sel.origin or self.desired_sel.source}')
                return
            self.stage.set_desired(sample)
        except ValueError as exc:
            self._warn_once('desired:' + str(exc)[:40], f'rejected desired features: {exc}')
            return
        self.get_logger().info(f'desired features set ({len(sample.labels)} components)')

    def _check_sources(self) -> str | None:
        """Return the error while ``features`` has several publishers (logged on change)."""
        err = self.feature_sources.conflict(self.params['allow_multiple_publishers'])
        now = time.monotonic()
        if err and (err != self._conflict or now - self._conflict_logged > 5.0):
            self.get_logger().error(err)
            self._conflict_logged = now
        elif not err and self._conflict:
            self.get_logger().info('one publisher on features again')
        self._conflict = err
        return err

    def _check_limits(self) -> None:
        """Warn once, at the first motion, when unlimited speeds may reach a real robot."""
        self._limits_checked = True
        p = self.params
        if p['max_linear'] > 0 and p['max_angular'] > 0:
            return
        # the simulator may not be discovered yet when the first features come (discovery
        # of each pair of processes is separate): look once it has had time
        self._limits_timer = self.create_timer(LIMITS_CHECK_DELAY, self._warn_unlimited)

    def _warn_unlimited(self) -> None:
        self._limits_timer.cancel()
        p = self.params
        if p['max_linear'] > 0 and p['max_angular'] > 0:
            return
        ns = self.get_namespace()
        if ('sim_robot', ns) in set(self.get_node_names_and_namespaces()):
            return
        self.get_logger().warning(
            'no speed limit (max_linear / max_angular = 0) and no simulator (sim_robot) in '
            'the graph: a real robot would get unbounded twists; see '
            'config/real_robot_template.yaml')

    def _on_features(self, msg: JointState) -> None:
        stamp = stamp_to_sec(msg.header.stamp)
        if stamp <= self._last_stamp:   # older, or a duplicate of the newest: never re-command
            self._warn_once('order', 'dropping features older than (or as old as) the newest '
                            'accepted ones')
            return
        self._last_stamp = stamp
        conflict = self._check_sources()
        if conflict is not None:        # whose features? refuse to move
            self._publish(ServoOutput(np.zeros(6), ServoStatus.CONFLICT, float('nan'),
                                      float('nan'), 0, conflict), msg.header)
            return
        if not self._limits_checked:
            self._check_limits()
        try:
            sample = sample_from_msg(msg)
        except ValueError as exc:
            sample = None
            reason = str(exc)
        if sample is not None:
            self._current = (sample, msg.header.frame_id, time.monotonic())
        out = self.stage.step(sample)
        if sample is None and self.stage.desired is not None:
            out = ServoOutput(out.twist, out.status, out.error_norm, out.cond, out.rank, reason)
        now = time.monotonic()
        self._first_features = self._first_features or now
        if (out.status is ServoStatus.FEATURES_LOST and self._last_valid is None
                and now - self._first_features < WAITING_GRACE):
            # nothing valid yet, the pipeline is starting (the first measurements can beat
            # the camera_info or s*): waiting, not lost; lost if it lasts
            out = ServoOutput(out.twist, ServoStatus.WAITING, out.error_norm, out.cond, out.rank,
                              f'waiting for the first valid features ({out.reason})')
        if out.status not in (ServoStatus.FEATURES_LOST, ServoStatus.WAITING):
            self._last_valid = time.monotonic()
            self._stale_reported = False
        self._publish(out, msg.header)

    def _watchdog(self) -> None:
        # holding still after convergence, the controller asked for idle: the simulator's
        # frames come at its idle heartbeat, and a late one commands nothing new
        timeout = self.params['idle_timeout' if self.holding else 'feature_timeout']
        if self._last_valid is None:
            return  # no valid features yet: nothing was ever commanded (a lost sample got 0)
        if time.monotonic() - self._last_valid <= timeout:
            return
        header = None
        out = ServoOutput(np.zeros(6), ServoStatus.FEATURES_LOST, float('nan'), float('nan'), 0,
                          f'no valid features for more than {timeout:g} s')
        if not self._stale_reported:
            self.get_logger().warning(out.reason + ': commanding zero twist')
            self._stale_reported = True
        self._publish(out, header)

    def _publish(self, out: ServoOutput, header, force_cmd: bool = False) -> None:
        self.last_output = out
        if self._stamped:
            msg = twist_to_msg(out.twist, stamped=True)
            if header is not None:
                msg.header.stamp = header.stamp
            else:
                msg.header.stamp = self.get_clock().now().to_msg()
            msg.header.frame_id = (header.frame_id if header is not None and header.frame_id
                                   else self.params['frames.camera'])
        else:
            msg = twist_to_msg(out.twist, stamped=False)
        dry = self.params['dry_run'] and not force_cmd
        (self.pub_dry if dry else self.pub_cmd).publish(msg)
        if self.arm is not None and not dry:
            self.arm.publish(out.twist, msg.header if self._stamped else None)
        if out.status is ServoStatus.CONVERGED and self.iterations is None:
            # the engine's definition (core/loop/engine.py): the commands applied before the
            # measurement that converged (this output's twist is not counted)
            self.iterations = self.commands
        if out.twist.any():
            self.commands += 1      # motions only: a converged loop holding still adds none
        self.holding = out.status is ServoStatus.CONVERGED and not out.twist.any()
        self._publish_status(out, msg.header.stamp if self._stamped else None)

    def _publish_status(self, out: ServoOutput, stamp) -> None:
        # at most STATUS_PERIOD apart while nothing changes; at once when the status or
        # its reason does
        now = time.monotonic()
        active = self.stage.active_law
        key = (out.status, out.reason, active)
        if key == self._last_status and now - self._last_status_time < STATUS_PERIOD:
            return
        self._last_status, self._last_status_time = key, now
        arr = DiagnosticArray()
        arr.header.stamp = stamp if stamp is not None else self.get_clock().now().to_msg()
        st = DiagnosticStatus()
        st.name = 'vs_ros/controller'
        st.hardware_id = 'visual_servo'
        ok = out.status in (ServoStatus.RUNNING, ServoStatus.CONVERGED, ServoStatus.WAITING)
        st.level = (DiagnosticStatus.OK if ok else DiagnosticStatus.ERROR
                    if out.status is ServoStatus.CONFLICT else DiagnosticStatus.WARN)
        st.message = out.reason or out.status.value
        st.values = [KeyValue(key='status', value=out.status.value),
                     KeyValue(key='converged', value=str(out.status is ServoStatus.CONVERGED)),
                     KeyValue(key='error_norm', value=repr(out.error_norm)),
                     KeyValue(key='condition_number', value=repr(out.cond)),
                     KeyValue(key='rank', value=str(out.rank)),
                     KeyValue(key='law', value=self.params['law']),
                     KeyValue(key='active_law', value=active),
                     KeyValue(key='lambda', value=repr(self.params['lambda'])),
                     KeyValue(key='desired_source', value=str(self.desired_sel.origin)),
                     KeyValue(key='dry_run', value=str(self.params['dry_run'])),
                     KeyValue(key='commands', value=str(self.commands)),
                     KeyValue(key='iterations', value=str(self.iterations
                                                          if self.iterations is not None
                                                          else self.commands))]
        if self.arm is not None:
            st.values += self.arm.status_values()
        arr.status = [st]
        self.pub_status.publish(arr)


def main(args=None) -> int:
    """Entry point of ``ros2 run vs_ros controller``."""
    return main_for(ControllerNode, args=args)


if __name__ == '__main__':
    raise SystemExit(main())
