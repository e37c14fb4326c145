"""
What every target kind builds on: the target model, the control family base, the kind entry.

:mod:`.target` (:class:`Target`), :mod:`.family` (:class:`ControlFamily`,
``depth.source``), :mod:`.kind` (:class:`TargetKind`, one registry entry) and
:mod:`.config` (a kind's parameter declarations).  The kind packages import
these; the registry (:mod:`vs_ros.core.kinds`) imports the kind packages.
"""
