"""
Recording, reading, plotting and replay of rosbag2 bags of the vs_ros topics.

* :mod:`.topics` — which topics a bag holds, their types and QoS roles;
* :mod:`.cdr` — the header stamp of a serialized message, without decoding it;
* :mod:`.record` — :class:`~.record.BagRecorder` (serialized subscriptions →
  rosbags writer) and the ``record`` entry point;
* :mod:`.reader` — :func:`~.reader.read_bag`, numpy time series per topic
  (needs ``rosbags`` only, no ROS installation);
* :mod:`.plot` — :func:`~.plot.plot_bag`, PNG figures plus the CSV data;
* :mod:`.replay` — :func:`~.replay.replay_bag`, republish recorded images.

The ROS-facing modules (record, replay) import rclpy; the reader and the
plotter do not, so a bag can be analysed on any machine with numpy,
matplotlib and rosbags.
"""
