"""
The vs_ros ROS 2 nodes (thin shells around :mod:`vs_ros.core`).

A node process runs one small computation per message, so the thread pools of
OpenBLAS and OpenCV only cost it: their workers spin between the many small
calls of a frame.  OpenBLAS's made a 2000 × 6 least-squares solve wait 30 ms
for them on a loaded machine instead of 0.2 ms; OpenCV's second thread spent
1.3 ms of CPU per VGA frame in the extractor, for no gain in wall time (its
small per-blob ROIs do not parallelise; docs/PERFORMANCE.md §7.10).  Node
processes therefore use one thread of each (:data:`THREAD_LIMITS`) unless the
user set the variable (or ``OMP_NUM_THREADS`` for OpenBLAS); this must happen
before numpy and cv2 are first imported, hence here (a process that imported
cv2 already gets ``cv2.setNumThreads``).  A ``tags`` extractor on a 1080p or 4K
camera is ~15–25 % faster in wall time with ``OPENCV_FOR_THREADS_NUM=2``, for
more CPU.
"""

import os as _os
import sys as _sys

#: variable → (value, the variables that, when set, mean the user chose)
THREAD_LIMITS = {
    'OPENBLAS_NUM_THREADS': ('1', ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS')),
    'OPENCV_FOR_THREADS_NUM': ('1', ('OPENCV_FOR_THREADS_NUM',)),
}


def apply_thread_limits(environ=_os.environ) -> None:
    """Set :data:`THREAD_LIMITS` in ``environ`` where the user did not choose."""
    for var, (value, chosen) in THREAD_LIMITS.items():
        if not any(environ.get(v) for v in chosen):
            environ[var] = value
            cv2 = _sys.modules.get('cv2')
            if var == 'OPENCV_FOR_THREADS_NUM' and cv2 is not None and environ is _os.environ:
                cv2.setNumThreads(int(value))     # loaded before us: the variable came late


apply_thread_limits()
