"""
Small vector helpers the per-frame code calls many times: the cross product and row norms.

``np.cross`` costs ~20 µs per call for two 3-vectors (axis handling, ``moveaxis``) and
``np.linalg.norm(P, axis=1)`` ~3 µs: in a feature's value and matrix, computed every
frame, they were the largest single costs (docs/PERFORMANCE.md §7.7).  Both functions
below do the same floating-point operations in the same order, so their results are
bit-for-bit those of numpy's.
"""

from __future__ import annotations

import numpy as np

__all__ = ['cross', 'row_norms']


def cross(a, b) -> np.ndarray:
    """Return ``a × b`` over the last axis of length 3 (broadcast), as ``np.cross`` does."""
    a = np.asarray(a)
    b = np.asarray(b)
    if a.shape == (3,) and b.shape == (3,) and a.dtype == b.dtype == np.float64:
        a0, a1, a2 = a.tolist()
        b0, b1, b2 = b.tolist()
        return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
    if a.shape[-1:] != (3,) or b.shape[-1:] != (3,):
        raise ValueError(f'cross needs vectors of length 3, got shapes {a.shape} and {b.shape}')
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def row_norms(P: np.ndarray) -> np.ndarray:
    """Return the Euclidean norms over the last axis of a real array (``np.linalg.norm``)."""
    P = np.asarray(P)
    return np.sqrt(np.add.reduce(P * P, axis=-1))
