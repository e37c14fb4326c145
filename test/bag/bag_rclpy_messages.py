"""Build the rclpy messages of the synthetic run of :mod:`bag_run_messages` (ROS 2 Python)."""

import bag_run_messages as R
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import Header


def header(i: int, frame: str = 'camera_optical') -> Header:
    """Header with the stamp of iteration ``i``."""
    sec, nsec = R.split(R.stamp_ns(i))
    return Header(stamp=Time(sec=sec, nanosec=nsec), frame_id=frame)


def image(i: int) -> Image:
    """Build the mono8 Image of iteration ``i``."""
    arr = R.image(i)
    return Image(header=header(i), height=R.IMAGE_H, width=R.IMAGE_W, encoding='mono8',
                 is_bigendian=0, step=R.IMAGE_W, data=arr.tobytes())


def camera_info(i: int) -> CameraInfo:
    """Build the CameraInfo of iteration ``i``."""
    P = [R.K[0, 0], 0.0, R.K[0, 2], 0.0, 0.0, R.K[1, 1], R.K[1, 2], 0.0, 0.0, 0.0, 1.0, 0.0]
    return CameraInfo(header=header(i), height=R.IMAGE_H, width=R.IMAGE_W,
                      distortion_model='plumb_bob', d=list(R.D), k=list(R.K.ravel()),
                      r=[1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0], p=P)


def features(i: int) -> JointState:
    """Build the control features and interaction matrix of iteration ``i``."""
    return JointState(header=header(i), name=list(R.LABELS), position=list(R.features(i)),
                      effort=list(R.interaction(i).ravel()))


def desired() -> JointState:
    """Desired features (stamped like iteration 0)."""
    return JointState(header=header(0), name=list(R.LABELS), position=list(R.DESIRED))


def measurements(i: int) -> JointState:
    """Measured points of iteration ``i``."""
    uv, q = R.measurements(i)
    return JointState(header=header(i), name=list(R.MEAS_NAMES), position=list(uv),
                      velocity=list(q))


#: an arm's joints (``joint_states``; published by sim_robot with robot.type arm)
JOINT_NAMES = tuple(f'joint_{k}' for k in range(1, 7))


def joint_positions(i: int) -> list[float]:
    """Joint positions of iteration ``i`` (rad): exact binary fractions."""
    return [0.125 * k + 0.0078125 * i for k in range(len(JOINT_NAMES))]


def joint_states(i: int) -> JointState:
    """Joint states of iteration ``i`` (an arm's ``joint_states``)."""
    return JointState(header=header(i, 'base_link'), name=list(JOINT_NAMES),
                      position=joint_positions(i))


def twist_stamped(i: int) -> TwistStamped:
    """Build the TwistStamped of iteration ``i``."""
    return TwistStamped(header=header(i), twist=twist(i))


def twist(i: int) -> Twist:
    """Build the plain Twist of iteration ``i``."""
    v = R.twist(i)
    t = Twist()
    t.linear.x, t.linear.y, t.linear.z = (float(x) for x in v[:3])
    t.angular.x, t.angular.y, t.angular.z = (float(x) for x in v[3:])
    return t


def pose(i: int) -> PoseStamped:
    """Camera pose of iteration ``i`` in frame 'target'."""
    p, q = R.pose(i)
    msg = PoseStamped(header=header(i, 'target'))
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(x) for x in p)
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = (float(x) for x in q)
    return msg


def status(i: int) -> DiagnosticArray:
    """Build the controller status of iteration ``i``."""
    st = DiagnosticStatus(level=DiagnosticStatus.OK, name='vs_ros/controller',
                          message='running',
                          values=[KeyValue(key=k, value=v)
                                  for k, v in R.status_values(i).items()])
    return DiagnosticArray(header=header(i), status=[st])
