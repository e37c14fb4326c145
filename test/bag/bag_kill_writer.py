"""
Write a synthetic run with :class:`DurableBagWriter` until killed (no ROS: the SIGKILL test).

``python bag_kill_writer.py BAG STORAGE FLUSH_PERIOD``: writes message ``i``
of ``features``, ``measurements`` and ``cmd_twist`` (as in
:mod:`bag_run_messages`) every 5 ms, with the bag time = the
``CLOCK_MONOTONIC`` time of the write (comparable with the test's clock),
and prints ``flushed <n>`` whenever the writer reports that the first ``n``
iterations are on disk.  Never exits by itself.
"""

import sys
import time

import bag_run_messages as R
import numpy as np
from rosbags.typesys import get_typestore, Stores

from vs_ros.bag.writer import Channel, DurableBagWriter

TS = get_typestore(Stores.ROS2_JAZZY)
JS = 'sensor_msgs/msg/JointState'


def _header(i):
    sec, nsec = R.split(R.stamp_ns(i))
    return TS.types['std_msgs/msg/Header'](
        stamp=TS.types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nsec), frame_id='cam')


def messages(i):
    """Return (relative topic, type, message) of iteration ``i``."""
    J, V = TS.types[JS], TS.types['geometry_msgs/msg/Vector3']
    v = R.twist(i)
    vals, q = R.measurements(i)
    none = np.zeros(0)
    return [('features', JS, J(header=_header(i), name=list(R.LABELS), position=R.features(i),
                               velocity=none, effort=R.interaction(i).ravel())),
            ('measurements', JS, J(header=_header(i), name=list(R.MEAS_NAMES), position=vals,
                                   velocity=q, effort=none)),
            ('cmd_twist', 'geometry_msgs/msg/Twist',
             TS.types['geometry_msgs/msg/Twist'](linear=V(*v[:3]), angular=V(*v[3:])))]


def main():
    """Write until killed."""
    bag, storage, period = sys.argv[1], sys.argv[2], float(sys.argv[3])
    w = DurableBagWriter(bag, storage, metadata={'vs_ros.test': 'kill'}, flush_period=period)
    chans = {rel: Channel('/' + rel, typ, []) for rel, typ, _ in messages(0)}
    reported, i = 0, 0
    while True:
        t = time.monotonic_ns()
        for rel, typ, msg in messages(i):
            w.put(chans[rel], t, TS.serialize_cdr(msg, typ))
        i += 1
        done = min(c.flushed for c in chans.values())
        if done > reported:
            reported = done
            print(f'flushed {done}', flush=True)
        time.sleep(0.005)


if __name__ == '__main__':
    main()
