"""
Fault injection for the vs_ros loop (issue 9: reliability under faults and bad input).

* :mod:`.fault_proxy`: a seeded relay that sits between two nodes (remap the
  upstream output, relay it to the name the downstream node subscribes) and
  drops, delays (jitter), reorders, duplicates, blanks or corrupts messages;
  usable inside a test node (:class:`~.fault_proxy.FaultRelay`) or as its own
  process (``python -m vs_ros.faults.fault_proxy``).
* :mod:`.report`: the summary table of the reliability cases
  (``python -m vs_ros.faults.report``), kept in ``docs/RELIABILITY.md``.
"""
