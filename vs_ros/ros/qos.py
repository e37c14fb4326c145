"""
QoS profiles used by the vs_ros topics.

* images and camera_info: sensor-data QoS (best effort, keep last 5), as
  camera drivers publish them;
* measurements, control features, commands, status: reliable, keep last,
  shallow (a late command is worse than none, but recorded ones must not be
  lost between our own nodes);
* desired features: reliable + transient local, so a controller that starts
  later still gets them.
"""

from rclpy.qos import (DurabilityPolicy, HistoryPolicy, qos_profile_sensor_data, QoSProfile,
                       ReliabilityPolicy)

SENSOR = qos_profile_sensor_data

RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)

LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
