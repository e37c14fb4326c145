"""
Recording, reading, plotting and replay of rosbag2 bags of the vs_ros topics.

* :mod:`.topics` — which topics a bag holds, their types and QoS roles;
* :mod:`.cdr` — the header stamp of a serialized message, without decoding it;
* :mod:`.record` — :class:`~.record.BagRecorder` (serialized subscriptions →
  writer thread) and the ``record`` entry point;
* :mod:`.writer` — :class:`~.writer.DurableBagWriter`, the rosbags writer on
  a thread that makes every message durable within ``flush_period`` (crash-safe);
* :mod:`.salvage` — read a killed or cut MCAP recording up to its last
  complete chunk (``mcap`` stream reader), :func:`~.salvage.recover`;
* :mod:`.reader` — :func:`~.reader.read_bag`, numpy time series per topic
  (needs ``rosbags`` and ``mcap`` only, no ROS installation);
* :mod:`.plot`, :mod:`.plot_scene` — :func:`~.plot.plot_bag`, PNG figures plus
  the CSV data; :mod:`.scene` — the recorded scenario, rebuilt for the plots;
  :mod:`.report` — one HTML page per run;
* :mod:`.replay` — :func:`~.replay.replay_bag`, republish recorded images.

The ROS-facing modules (record, replay) import rclpy; the reader and the
plotter do not, so a bag can be analysed on any machine with numpy,
matplotlib and rosbags.
"""
