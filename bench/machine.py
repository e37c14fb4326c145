"""
Shared helpers of the benchmarks: what machine ran them, and timing statistics.

Every benchmark prints :func:`machine_info` first, so a figure is never separated
from the platform, CPU, core count, load and library versions it was measured on.
"""

from __future__ import annotations

import gc
import os
import platform
import time
from typing import Callable, Sequence

import numpy as np


def cpu_model() -> str:
    """CPU model name from ``/proc/cpuinfo`` (or what :mod:`platform` knows)."""
    try:
        with open('/proc/cpuinfo') as f:
            for line in f:
                if line.startswith('model name'):
                    return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_info(extra: Sequence[str] = ()) -> str:
    """One paragraph: platform, CPU, cores, load, Python/numpy/scipy/OpenCV versions."""
    parts = [f'platform {platform.platform()}', f'CPU {cpu_model()} x{os.cpu_count()}',
             f'python {platform.python_version()}', f'numpy {np.__version__}']
    try:
        import scipy
        parts.append(f'scipy {scipy.__version__}')
    except ImportError:
        pass
    try:
        import cv2
        parts.append(f'opencv {cv2.__version__}')
    except ImportError:
        pass
    parts.append(f'load average {load_average()}')
    for var in ('OPENBLAS_CORETYPE', 'OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS',
                'OPENCV_FOR_THREADS_NUM'):
        if os.environ.get(var):
            parts.append(f'{var}={os.environ[var]}')
    parts.extend(extra)
    return ' | '.join(parts)


def load_average() -> str:
    """``1/5/15-min`` load averages (other processes share the CPU: read figures with it)."""
    try:
        return ' '.join(f'{x:.2f}' for x in os.getloadavg())
    except OSError:
        return 'n/a'


def stats(samples, unit: str = 'us', scale: float = 1.0) -> str:
    """``median p99 min max`` of ``samples`` (times ``scale``), formatted with ``unit``."""
    a = np.asarray(samples, dtype=float) * scale
    return (f'median {np.median(a):9.2f}  p99 {np.percentile(a, 99):9.2f}  '
            f'min {a.min():9.2f}  max {a.max():9.2f} {unit}')


def time_calls(fn: Callable[[], object], n: int) -> np.ndarray:
    """``n`` per-call durations of ``fn()`` in seconds (GC off while timing)."""
    out = np.empty(n)
    clock = time.perf_counter
    enabled = gc.isenabled()
    gc.disable()
    try:
        for i in range(n):
            t0 = clock()
            fn()
            out[i] = clock() - t0
    finally:
        if enabled:
            gc.enable()
    return out


def interleaved(candidates: dict, rounds: int, per_round: int) -> dict:
    """
    Time every candidate ``rounds`` times, ``per_round`` calls each, interleaved.

    Interleaving spreads the load of other processes evenly over the candidates,
    so their ratios stay meaningful on a shared machine.
    """
    for fn in candidates.values():      # warm-up (imports, caches, first allocations)
        for _ in range(200):
            fn()
    res = {name: [] for name in candidates}
    for _ in range(rounds):
        for name, fn in candidates.items():
            res[name].append(time_calls(fn, per_round))
    return {name: np.concatenate(v) for name, v in res.items()}


def numpy_floor(calls: int = 2000) -> dict:
    """
    Median cost (µs) of the smallest units a vectorised step is made of, on this machine now.

    ``numpy call``: one ``np.add`` of two 6-vectors into an output (what every
    small numpy call costs at least); ``6x6 matmul``: one small BLAS-backed
    product.  A figure divided by these is comparable between machines and loads.
    """
    a, b, c = np.ones(6), np.ones(6), np.empty(6)
    A = np.ones((6, 6))
    out = {}
    for name, fn in (('numpy call', lambda: np.add(a, b, out=c)), ('6x6 matmul', lambda: A @ A)):
        for _ in range(200):
            fn()
        out[name] = float(np.median(time_calls(fn, calls))) * 1e6
    return out


def floor_line(floor: dict) -> str:
    """``floor: numpy call 0.45 us | 6x6 matmul 1.10 us`` (measured in this run)."""
    return 'floor (this run): ' + ' | '.join(f'{k} {v:.2f} us' for k, v in floor.items())
