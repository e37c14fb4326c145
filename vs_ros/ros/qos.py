"""
QoS profiles used by the vs_ros topics.

* images and camera_info: sensor-data QoS (best effort, keep last 5), as
  camera drivers publish them;
* measurements, control features, commands, status: reliable, keep last,
  shallow (a late command is worse than none, but recorded ones must not be
  lost between our own nodes);
* desired features: reliable + transient local, so a controller that starts
  later still gets them;
* what the extractor, the feature node and the simulator *subscribe* to for
  their next step (images, measurements, commands): keep last **1**, so a node
  that falls behind processes the newest sample, not a queue of stale ones
  (publishers keep their history: a recorder with its own deep subscription
  still gets every message).  The controller keeps a queue of 10 for the
  control features: it orders them by stamp itself (newest wins, older and
  duplicated stamps are dropped and logged).
"""

from rclpy.qos import (DurabilityPolicy, HistoryPolicy, qos_profile_sensor_data, QoSProfile,
                       ReliabilityPolicy)

SENSOR = qos_profile_sensor_data


def keep_last(depth: int, reliable: bool = True, latched: bool = False) -> QoSProfile:
    """Return a KEEP_LAST profile of ``depth``: reliable or best effort, transient-local or not."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=(ReliabilityPolicy.RELIABLE if reliable
                                   else ReliabilityPolicy.BEST_EFFORT),
                      durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                                  else DurabilityPolicy.VOLATILE))


RELIABLE = keep_last(10)

#: publisher side of the loop's reliable topics: a deep history, so that a reader that stalls
#: for a moment (e.g. a recorder writing its bag) is re-sent what it missed instead of losing
#: it (half a second at 200 Hz); it costs memory, not latency
RELIABLE_OUT = keep_last(100)

#: subscription side of the loop's topics: the newest sample only (see the module docstring)
LATEST = keep_last(1)

#: subscription side of the images: sensor-data QoS, the newest image only
LATEST_SENSOR = keep_last(1, reliable=False)

LATCHED = keep_last(1, latched=True)

#: the controller's ``status`` (published on change): reliable with a deep history, as
#: RELIABLE_OUT, and kept for late joiners — a monitor or ``ros2 topic echo`` that matches after
#: the controller said ``running`` still learns it (vs-ros run once printed "waiting for the
#: controller" through a whole run); volatile subscribers match it unchanged
STATUS_OUT = keep_last(100, latched=True)

#: subscription side of ``status`` for a late joiner that wants the current status
STATUS_IN = keep_last(10, latched=True)
