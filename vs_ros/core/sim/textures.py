"""
Ray-castable textured squares: planar bitmaps (fiducial tags) seen through any camera model.

A :class:`TexturedSquares` group has the interface of :mod:`.primitives`
(``hit``, ``classify``, ``bound_points``) plus ``shade(u, elem)``: the grey
level of the texture where ray ``u`` meets element ``elem``.  The texture is
piecewise constant (one value per cell, nearest cell, no interpolation), so
the renderer's supersampling integrates the exact printed pattern; a pixel
is *interior* (one centre ray suffices) only when the cells its footprint on
the plane touches all have the same grey level.

The back of a square (rays meeting it from behind its ``front`` normal) is
drawn with the ``back`` grey level, as a printed sheet looks from behind.
"""

from __future__ import annotations

import numpy as np

from .primitives import _rows
from ..geometry.vectors import cross

__all__ = ['TexturedSquares']


class TexturedSquares:
    """
    Square bitmaps on planes, camera frame.

    ``origins`` (n, 3): the texture's corner at cell (row 0, col 0);
    ``ex``/``ey`` (n, 3): unit in-plane directions of increasing column / row;
    ``cell`` (n,): cell size (m); ``textures``: (n, R, C) uint8 or float grey
    levels, row 0 first; the front face is the side ``ex × ey`` points away
    from (a camera in front sees columns to its right when rows go down).
    """

    def __init__(self, origins, ex, ey, cell, textures, back: float = 255.0):
        """Validate shapes; normalise and orthogonalise nothing (the caller gives a frame)."""
        self.o = np.atleast_2d(np.asarray(origins, dtype=float))
        self.ex = np.atleast_2d(np.asarray(ex, dtype=float))
        self.ey = np.atleast_2d(np.asarray(ey, dtype=float))
        self.cell = np.asarray(cell, dtype=float).reshape(-1)
        tex = np.asarray(textures, dtype=float)
        if tex.ndim == 2:
            tex = tex[None]
        n = len(self.o)
        if not (len(self.ex) == len(self.ey) == len(self.cell) == len(tex) == n):
            raise ValueError('textured square parameters must have the same length')
        if tex.ndim != 3 or min(tex.shape[1:]) < 1:
            raise ValueError(f'textures must be (n, rows, cols), got {tex.shape}')
        if not (np.isfinite(self.o).all() and np.isfinite(self.ex).all()
                and np.isfinite(self.ey).all() and np.all(self.cell > 0)):
            raise ValueError('textured squares need finite frames and cell sizes > 0')
        if (np.abs(np.linalg.norm(self.ex, axis=1) - 1) > 1e-9).any() or (
                np.abs(np.linalg.norm(self.ey, axis=1) - 1) > 1e-9).any() or (
                np.abs(np.einsum('ij,ij->i', self.ex, self.ey)) > 1e-9).any():
            raise ValueError('ex and ey must be orthonormal')
        self.tex = tex
        self.rows, self.cols = tex.shape[1], tex.shape[2]
        self.n = cross(self.ey, self.ex)            # towards the front-side viewer
        self.h = np.einsum('ij,ij->i', self.n, self.o)
        self.back = float(back)
        #: renderer compatibility: one nominal grey level per element
        self.intensity = tex.reshape(n, -1).mean(axis=1)

    def __len__(self) -> int:
        """Return the number of squares."""
        return len(self.o)

    def _plane(self, u, elem):
        """``n·u``, ray parameter ``t`` and the (col, row) cell coordinates of the hit."""
        k = _rows(len(self.o), elem)      # one tag: broadcast, not gather
        nu = np.einsum('ij,ij->i', u, self.n[k])
        t = self.h[k] / np.where(np.abs(nu) > 1e-300, nu, 1e-300)
        X = t[:, None] * u - self.o[k]
        c = np.einsum('ij,ij->i', X, self.ex[k]) / self.cell[k]
        r = np.einsum('ij,ij->i', X, self.ey[k]) / self.cell[k]
        return nu, t, c, r

    def _inside(self, c, r):
        return (c >= 0) & (c <= self.cols) & (r >= 0) & (r <= self.rows)

    def hit(self, u, elem):
        """Ray–plane intersection inside the square (inf on a miss)."""
        _, t, c, r = self._plane(u, elem)
        ok = (t > 0) & np.isfinite(t) & self._inside(c, r)
        return np.where(ok, t, np.inf)

    def hit_shade(self, u, elem):
        """Return :meth:`hit` and :meth:`shade` of the same rays, with one plane intersection."""
        nu, t, c, r = self._plane(u, elem)
        ok = (t > 0) & np.isfinite(t) & self._inside(c, r)
        with np.errstate(invalid='ignore'):
            val = self._cell(elem, np.nan_to_num(c), np.nan_to_num(r))
        return np.where(ok, t, np.inf), np.where(nu < 0, val, self.back)

    def shade(self, u, elem):
        """Grey level where rays ``u`` meet elements ``elem`` (the texture, or ``back``)."""
        nu, _, c, r = self._plane(u, elem)
        with np.errstate(invalid='ignore'):
            val = self._cell(elem, np.nan_to_num(c), np.nan_to_num(r))
        return np.where(nu < 0, val, self.back)       # front: the ray goes against n

    def classify(self, u, delta, elem):
        """Footprint of the pixel on the plane against the square's edge and the cell lines."""
        nu, t, c, r = self._plane(u, elem)
        sd = np.sin(delta)
        edge = np.abs(nu) < 2.0 * sd
        anu = np.where(edge, 1.0, np.abs(nu))
        m = (2.0 * sd * np.abs(t) * (1.0 + 2.0 / anu) + 1e-12) / self.cell[elem]   # in cells
        front = t > 0
        with np.errstate(invalid='ignore'):
            near = (c >= -m) & (c <= self.cols + m) & (r >= -m) & (r <= self.rows + m)
            inside = (c > m) & (c < self.cols - m) & (r > m) & (r < self.rows - m) & (m < 0.5)
        cand = edge | (front & near)
        interior = ~edge & front & inside
        if np.any(interior):            # the footprint's cells (≤ 2 × 2) all of one grey level
            k = np.flatnonzero(interior)
            e, ck, rk, mk = elem[k], c[k], r[k], m[k]
            ref = self._cell(e, ck - mk, rk - mk)
            same = ((self._cell(e, ck + mk, rk - mk) == ref)
                    & (self._cell(e, ck - mk, rk + mk) == ref)
                    & (self._cell(e, ck + mk, rk + mk) == ref))
            interior[k] = same
        return cand, interior

    def _cell(self, elem, c, r):
        """Texture value of the cell containing cell coordinates ``(c, r)`` (clipped)."""
        ci = np.clip(np.floor(c), 0, self.cols - 1).astype(np.int64)
        ri = np.clip(np.floor(r), 0, self.rows - 1).astype(np.int64)
        return self.tex[elem, ri, ci]

    def bound_points(self, per_edge: int = 16):
        """Points along the four edges, pushed 0.1 % outward from the centre."""
        W = (self.cols * self.cell)[:, None] * self.ex
        H = (self.rows * self.cell)[:, None] * self.ey
        corners = np.stack([self.o, self.o + W, self.o + W + H, self.o + H], axis=1)
        s = np.linspace(0.0, 1.0, per_edge, endpoint=False)
        a, b = corners, np.roll(corners, -1, axis=1)
        pts = (a[:, :, None] + s[None, None, :, None] * (b - a)[:, :, None]).reshape(
            len(self.o), -1, 3)
        ctr = corners.mean(axis=1)
        return ctr[:, None] + 1.001 * (pts - ctr[:, None]), np.zeros(len(self.o), bool)
