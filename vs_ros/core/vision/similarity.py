"""
Least-squares 2-D similarity transforms (rotation, uniform scale, translation).

A similarity is stored as two complex numbers ``(a, t)`` acting on image
points written ``z = u + i v``: ``z' = a z + t`` (``|a|`` = scale,
``arg a`` = rotation).  Reflections are excluded, so the cyclic order of
points about their centroid is preserved.
"""

from __future__ import annotations

import numpy as np

__all__ = ['IDENTITY', 'fit_similarity', 'apply_similarity', 'compose', 'to_complex',
           'similarity_angle']

IDENTITY = (1.0 + 0.0j, 0.0 + 0.0j)


def _points(uv) -> np.ndarray:
    return np.asarray(uv, dtype=float).reshape(-1, 2)


def to_complex(uv: np.ndarray) -> np.ndarray:
    """Return ``u + i v`` for ``(N, 2)`` points."""
    p = _points(uv)
    return p[:, 0] + 1j * p[:, 1]


#: up to this many points the transforms run on Python complex numbers: 5-10 µs instead of
#: 15-50 µs of numpy calls on tiny arrays (the tracker fits and applies two a frame); the
#: same formulas, results equal to the numpy path's to the last bits (≤ 1e-12 relative)
SCALAR_MAX = 8


def fit_similarity(src: np.ndarray, dst: np.ndarray) -> tuple[complex, complex]:
    """
    Least-squares similarity mapping ``src`` onto ``dst`` (both ``(M, 2)``).

    ``M = 0`` gives the identity and ``M = 1`` (or coincident points) a pure
    translation.  Closed form: with centred ``z``, ``w``,
    ``a = Σ conj(z) w / Σ |z|²``, ``t = w̄ − a z̄``.
    """
    ps, pd = _points(src), _points(dst)
    if ps.shape != pd.shape:
        raise ValueError(f'src and dst must have the same shape, got {ps.shape[:1]}, '
                         f'{pd.shape[:1]}')
    if ps.shape[0] == 0:
        return IDENTITY
    if ps.shape[0] <= SCALAR_MAX:
        return _fit_py(ps.tolist(), pd.tolist())
    zs, zd = to_complex(ps), to_complex(pd)
    ms, md = zs.mean(), zd.mean()
    z, w = zs - ms, zd - md
    den = float(np.sum(np.abs(z) ** 2))
    if den < 1e-12:
        return 1.0 + 0.0j, complex(md - ms)
    a = complex(np.sum(np.conj(z) * w) / den)
    if abs(a) < 1e-12:
        return 1.0 + 0.0j, complex(md - ms)
    return a, complex(md - a * ms)


def _fit_py(src: list, dst: list) -> tuple[complex, complex]:
    """:func:`fit_similarity` on lists of ``[u, v]`` (same formulas, Python complex numbers)."""
    zs = [complex(u, v) for u, v in src]
    zd = [complex(u, v) for u, v in dst]
    ms = md = 0j
    for a, b in zip(zs, zd):
        ms += a
        md += b
    ms /= len(zs)
    md /= len(zs)
    den = 0.0
    num = 0j
    for a, b in zip(zs, zd):
        z = a - ms
        den += z.real * z.real + z.imag * z.imag
        num += z.conjugate() * (b - md)
    if den < 1e-12:
        return 1.0 + 0.0j, md - ms
    a = num / den
    if abs(a) < 1e-12:
        return 1.0 + 0.0j, md - ms
    return a, md - a * ms


def apply_similarity(sim: tuple[complex, complex], uv: np.ndarray) -> np.ndarray:
    """Apply ``z' = a z + t`` to ``(N, 2)`` points."""
    a, t = sim
    p = _points(uv)
    if p.shape[0] <= SCALAR_MAX:
        a, t = complex(a), complex(t)
        out = []
        for u, v in p.tolist():
            z = a * complex(u, v) + t
            out.append((z.real, z.imag))
        return np.array(out, dtype=float).reshape(-1, 2)
    z = a * to_complex(p) + t
    return np.stack([z.real, z.imag], axis=-1)


def compose(s2: tuple[complex, complex], s1: tuple[complex, complex]) -> tuple[complex, complex]:
    """Return ``s2 ∘ s1`` (apply ``s1`` first)."""
    return s2[0] * s1[0], s2[0] * s1[1] + s2[1]


def similarity_angle(sim: tuple[complex, complex]) -> float:
    """Rotation angle of a similarity, in radians, in (−π, π]."""
    return float(np.angle(sim[0]))
