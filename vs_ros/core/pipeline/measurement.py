"""Measured image features as they travel from extraction to feature computation.

A :class:`Measurement` is a labelled float vector, e.g. ``p0.u, p0.v, p1.u …``
for tracked dots, with a per-entry quality (0 = lost) and the validity of each
tracked primitive.  It is what the ``feature_extractor`` node publishes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Measurement:
    """Labelled image measurements; NaN values and zero quality mark lost entries."""

    labels: tuple[str, ...]
    values: np.ndarray
    quality: np.ndarray

    def __post_init__(self):
        v = np.asarray(self.values, dtype=float)
        q = np.asarray(self.quality, dtype=float)
        if v.ndim != 1 or v.shape != q.shape or len(self.labels) != v.shape[0]:
            raise ValueError(f'measurement of {len(self.labels)} labels, {v.shape} values and '
                             f'{q.shape} qualities')
        object.__setattr__(self, 'values', v)
        object.__setattr__(self, 'quality', q)

    @property
    def valid(self) -> bool:
        """True when every entry is finite and has a non-zero quality."""
        return bool(self.values.size) and bool(np.all(np.isfinite(self.values))
                                               & np.all(self.quality > 0))

    @classmethod
    def from_points(cls, uv: np.ndarray, valid: np.ndarray, prefix: str = 'p') -> 'Measurement':
        """Dots ``(N, 2)`` pixel positions with validity → ``p{i}.u, p{i}.v`` entries."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        valid = np.asarray(valid, dtype=bool).reshape(-1)
        labels = tuple(f'{prefix}{i}.{c}' for i in range(uv.shape[0]) for c in ('u', 'v'))
        vals = np.where(valid[:, None], uv, np.nan).reshape(-1)
        q = np.repeat(valid.astype(float), 2)
        return cls(labels, vals, q)

    def points(self, n: int, prefix: str = 'p') -> tuple[np.ndarray, np.ndarray]:
        """``(uv (n, 2), valid (n,))`` of dots ``p0 … p{n-1}``; raises if labels differ."""
        expected = tuple(f'{prefix}{i}.{c}' for i in range(n) for c in ('u', 'v'))
        if self.labels != expected:
            raise ValueError(f'expected point measurements {expected[:4]}… ({2 * n} entries), '
                             f'got {self.labels[:4]}… ({len(self.labels)} entries)')
        uv = self.values.reshape(n, 2)
        valid = np.isfinite(uv).all(axis=1) & (self.quality.reshape(n, 2) > 0).all(axis=1)
        return uv, valid
