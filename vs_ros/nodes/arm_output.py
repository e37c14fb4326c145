"""
The controller's joint output for an arm (``arm.model`` set): twist → joint velocities.

Subscribes ``joint_states`` (sensor_msgs/JointState, the arm's positions by
joint name: the simulator's, or ros2_control's joint_state_broadcaster) and, for
every twist the controller publishes, publishes the joint velocities of
:class:`~vs_ros.core.arm.twist_to_joints.TwistToJoints` twice:

* ``<arm.controller_name>/commands`` — ``std_msgs/Float64MultiArray``, the
  joints in the arm model's order, what a ros2_control
  ``JointGroupVelocityController`` listens to;
* ``joint_commands`` — ``sensor_msgs/JointState`` velocities by name, stamped
  with the image stamp (what the simulated arm obeys, frame by frame).

The joint positions used are those stamped with the twist's image stamp when
they arrived (the lockstep simulator publishes them with each frame), else the
newest ones when newer than the twist; otherwise the answer waits for them
(at most :data:`WAIT_FOR_JOINTS` s, then the newest ones).  Without any joint
state, or on a bad one (NaN, a joint missing), the command is zero and the
status says why.
"""

from __future__ import annotations

from collections import OrderedDict
import time

from diagnostic_msgs.msg import KeyValue
import numpy as np
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from .runtime import TOPIC_JOINT_COMMANDS, TOPIC_JOINT_STATES
from ..core.arm.config import ArmSetup, configure_step
from ..core.arm.twist_to_joints import JointCommand
from ..ros.qos import RELIABLE, RELIABLE_OUT

__all__ = ['ArmOutput', 'TOPIC_JOINT_STATES', 'TOPIC_JOINT_COMMANDS', 'joint_positions']

#: longest wait for the joint state of a twist's stamp (s)
WAIT_FOR_JOINTS = 0.5
_KEEP = 32


def joint_positions(msg: JointState, names) -> np.ndarray:
    """Positions of ``names`` from a JointState (any order); ValueError if one is missing."""
    index = {n: i for i, n in enumerate(msg.name)}
    missing = [n for n in names if n not in index]
    if missing or len(msg.position) != len(msg.name):
        raise ValueError(f'joint_states lacks {", ".join(missing) or "positions"}')
    q = np.array([msg.position[index[n]] for n in names], dtype=float)
    if not np.isfinite(q).all():
        raise ValueError('joint_states has NaN or inf positions')
    return q


class ArmOutput:
    """Joint-velocity publishers and the twist-to-joints step of one controller node."""

    def __init__(self, node, values):
        """Build the step from the node's ``arm.*`` parameters; create the topics."""
        self.node = node
        self.setup = ArmSetup.from_params(values)
        self.step = self.setup.twist_to_joints(values)
        self.names = self.setup.arm.joint_names
        topic = f'{values["arm.controller_name"].strip("/")}/commands'
        self.pub_group = node.create_publisher(Float64MultiArray, topic, RELIABLE_OUT)
        self.pub_joints = node.create_publisher(JointState, TOPIC_JOINT_COMMANDS, RELIABLE_OUT)
        node.create_subscription(JointState, TOPIC_JOINT_STATES, self._on_joint_states,
                                 RELIABLE)
        self._by_stamp: OrderedDict = OrderedDict()     # (sec, nanosec) -> q
        self._latest = None                             # (stamp seconds, q)
        self._pending = None                            # (twist, header, monotonic time)
        self.last: JointCommand | None = None
        self.joint_error = ''

    def configure(self, values) -> None:
        """Apply live changes of the ``arm.*`` tuning parameters."""
        configure_step(self.step, values)

    def _on_joint_states(self, msg: JointState) -> None:
        try:
            q = joint_positions(msg, self.names)
        except ValueError as exc:
            self.joint_error = str(exc)
            return
        self.joint_error = ''
        st = msg.header.stamp
        key = (st.sec, st.nanosec)
        self._by_stamp[key] = q
        while len(self._by_stamp) > _KEEP:
            self._by_stamp.popitem(last=False)
        self._latest = (st.sec + 1e-9 * st.nanosec, q)
        if self._pending is not None:
            twist, header, _ = self._pending
            if header is None or (header.stamp.sec, header.stamp.nanosec) == key:
                self._pending = None
                self._send(twist, header, q)

    def _joints_for(self, header):
        if header is not None:
            q = self._by_stamp.get((header.stamp.sec, header.stamp.nanosec))
            if q is not None:
                return q
        if self._latest is None:
            return None
        t = 0.0 if header is None else header.stamp.sec + 1e-9 * header.stamp.nanosec
        return self._latest[1] if self._latest[0] >= t else None

    def publish(self, twist: np.ndarray, header) -> None:
        """Publish the joint velocities of ``twist`` (answering ``header``'s stamp)."""
        if not twist.any():                 # zero twist: zero joints, no state needed
            self._pending = None
            self._send(twist, header, None)
            return
        q = self._joints_for(header)
        if q is None:
            pend = self._pending
            if pend is not None and time.monotonic() - pend[2] > WAIT_FOR_JOINTS:
                q = None if self._latest is None else self._latest[1]
            if q is None:
                self._pending = (twist, header, time.monotonic())
                return
        self._pending = None
        self._send(twist, header, q)

    def _send(self, twist, header, q) -> None:
        if q is None:
            why = self.joint_error or ('' if not twist.any() else 'no joint_states yet')
            cmd = self.step.zero(why, twist)
        else:
            cmd = self.step.command(q, twist)
        if not cmd.ok and twist.any():
            self.node.get_logger().warning(f'zero joint command: {cmd.error}',
                                           throttle_duration_sec=5.0)
        self.last = cmd
        self.pub_group.publish(Float64MultiArray(data=[float(x) for x in cmd.qdot]))
        js = JointState()
        if header is not None:
            js.header.stamp = header.stamp
        else:
            js.header.stamp = self.node.get_clock().now().to_msg()
        js.name = list(self.names)
        js.velocity = [float(x) for x in cmd.qdot]
        self.pub_joints.publish(js)

    def status_values(self) -> list:
        """Diagnostic key-values: damping, nearest joint to its limit, scaling, error."""
        c = self.last
        if c is None:
            return [KeyValue(key='arm', value=self.setup.arm.name)]
        near = self.names[c.nearest_joint] if c.nearest_joint >= 0 else ''
        return [KeyValue(key='arm', value=self.setup.arm.name),
                KeyValue(key='arm_damping', value=repr(c.damping)),
                KeyValue(key='arm_sigma_min', value=repr(c.sigma_min)),
                KeyValue(key='arm_velocity_scale', value=repr(c.scale)),
                KeyValue(key='arm_nearest_joint', value=near),
                KeyValue(key='arm_nearest_margin', value=repr(c.nearest_margin)),
                KeyValue(key='arm_nearest_fraction', value=repr(c.nearest_fraction)),
                KeyValue(key='arm_error', value=c.error)]
