"""
Measured image features as they travel from extraction to feature computation.

A :class:`Measurement` is a labelled float vector, e.g. ``p0.u, p0.v, p1.u …``
for tracked dots, with a per-entry quality (0 = lost) and the validity of each
tracked primitive.  It is what the ``feature_extractor`` node publishes.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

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
        """Return True when every entry is finite and has a non-zero quality."""
        return bool(self.values.size) and bool(np.all(np.isfinite(self.values))
                                               & np.all(self.quality > 0))

    def __add__(self, other: 'Measurement') -> 'Measurement':
        """Concatenate two measurements (e.g. a sphere's moments and its marks)."""
        return Measurement(self.labels + other.labels,
                           np.concatenate([self.values, other.values]),
                           np.concatenate([self.quality, other.quality]))

    @classmethod
    def from_points(cls, uv: np.ndarray, valid: np.ndarray, prefix: str = 'p') -> 'Measurement':
        """Dots ``(N, 2)`` pixel positions with validity → ``p{i}.u, p{i}.v`` entries."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        valid = np.asarray(valid, dtype=bool).reshape(-1)
        labels = tuple(f'{prefix}{i}.{c}' for i in range(uv.shape[0]) for c in ('u', 'v'))
        vals = np.where(valid[:, None], uv, np.nan).reshape(-1)
        q = np.repeat(valid.astype(float), 2)
        return cls(labels, vals, q)

    def get(self, labels) -> np.ndarray:
        """Values of the given labels (raises ValueError naming a missing one)."""
        index = {lbl: i for i, lbl in enumerate(self.labels)}
        try:
            return self.values[[index[lbl] for lbl in labels]]
        except KeyError as exc:
            raise ValueError(f'measurement has no entry {exc.args[0]!r}') from None

    def _index(self, n: int, prefix: str):
        key = (self.labels, n, prefix)
        idx = _POINT_INDEX.get(key)
        if idx is None:
            idx = _point_index(self.labels, n, prefix)
            if len(_POINT_INDEX) > 64:          # a stream has one or two layouts
                _POINT_INDEX.clear()
            _POINT_INDEX[key] = idx
        return idx

    def points_py(self, n: int, prefix: str = 'p') -> list | None:
        """
        Return the dots of :meth:`points` as a flat list ``[u0, v0, …]`` if all valid, or None.

        None when a dot is lost (NaN, inf or zero quality): :meth:`points` says which.
        Plain Python, for the nodes' few points per frame.
        """
        idx = self._index(n, prefix)
        vals, qual = self.values.tolist(), self.quality.tolist()
        if idx is not _IDENTITY:
            vals = [vals[i] for i in idx]
            qual = [qual[i] for i in idx]
        if not (_isfinite(sum(vals)) and all(q > 0.0 for q in qual)):
            return None       # a lost dot (or a sum that overflows: points() decides)
        return vals

    def points(self, n: int, prefix: str = 'p') -> tuple[np.ndarray, np.ndarray]:
        """``(uv (n, 2), valid (n,))`` of dots ``{prefix}0 … {prefix}{n-1}``."""
        idx = self._index(n, prefix)
        if idx is _IDENTITY:                     # the extractor's own layout: no gather
            uv = self.values.reshape(n, 2)
            q = self.quality.reshape(n, 2)
        else:
            uv = self.values[idx].reshape(n, 2)
            q = self.quality[idx].reshape(n, 2)
        valid = np.isfinite(uv).all(axis=1) & (q > 0).all(axis=1)
        return uv, valid


_isfinite = math.isfinite
#: ``(labels, n, prefix)`` → the indices of ``{prefix}{i}.u/v`` (labels repeat every frame)
_POINT_INDEX: dict = {}
_IDENTITY = object()


def _point_index(labels: tuple, n: int, prefix: str):
    """Return the indices of the ``n`` points' entries in ``labels`` (or :data:`_IDENTITY`)."""
    wanted = [f'{prefix}{i}.{c}' for i in range(n) for c in ('u', 'v')]
    index = {lbl: i for i, lbl in enumerate(labels)}
    missing = [w for w in wanted if w not in index]
    if missing:
        raise ValueError(f'expected point measurements {wanted[:2]}… ({2 * n} entries); '
                         f'missing {missing[:2]}… (got {len(labels)} entries)')
    idx = [index[w] for w in wanted]
    return _IDENTITY if idx == list(range(len(labels))) else idx
