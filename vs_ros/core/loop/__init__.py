"""
The closed-loop engine: one definition of an iteration and of convergence.

:mod:`.engine` (``run_loop``, ``Result``, ``Observer``), :mod:`.stops` (stop rules),
:mod:`.observers` (field of view, teaching, depth scaling, …), :mod:`.scenario`
(a scenario's stages as a loop, and ``run(scenario, …)``).
"""
