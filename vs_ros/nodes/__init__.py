"""
The vs_ros ROS 2 nodes (thin shells around :mod:`vs_ros.core`).

A node process runs one small computation per message, so OpenBLAS's worker
threads only cost it: they spin between the many tiny BLAS calls of a step and,
on a loaded machine, a 2000 × 6 least-squares solve waits 30 ms for them instead
of 0.2 ms (docs/PERFORMANCE.md).  Node processes therefore use one BLAS thread
unless ``OPENBLAS_NUM_THREADS`` (or ``OMP_NUM_THREADS``) is set; this must
happen before numpy is first imported, hence here.
"""

import os as _os

if not any(_os.environ.get(v) for v in ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS')):
    _os.environ['OPENBLAS_NUM_THREADS'] = '1'
