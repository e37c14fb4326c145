"""
Fused image-point IBVS step: pixel points and depths → camera twist, in one pass.

The ``point_xy`` family (``s = (x, y)`` per point and its interaction matrix,
thesis 2.1) followed by
:meth:`ServoStage.step <vs_ros.core.stages.servo.ServoStage.step>`, for a
perspective camera, in a few vectorised calls instead of the staged path's
``pixel_to_metric`` → ``PointsXY.from_image`` → ``interaction_matrix`` →
``FeatureSample`` → ``step``.  It is the core's fast path for a program that
has the pixels and the depths in one process (a notebook, an in-process robot
driver, a benchmark); the nodes keep the staged path, because there the
features and the control law live in two processes.

How: every entry of ``[s − s* | L]`` for one point is a linear combination of
the monomials ``1, u, v, 1/Z, u/Z, v/Z, uv, u², v²`` of its pixel coordinates
``(u, v)`` and depth ``Z`` (``x = (u − u0)/fu`` and ``y = (v − v0)/fv`` are affine
in them), all found in the outer product ``Φ = (u, v, 1) ⊗ (u, v, 1, 1/Z)``.
So the stage's work array is ``Φ M + C``: one multiplication for ``Φ``, one
matrix product with a constant ``12 × 14`` map ``M`` built from the
intrinsics, plus the constant ``−s*``; :meth:`ServoStage.step_work` does the
rest.  The
result is the staged path's (same status, reason, rank; twist and ``cond`` to
~1e-15 relative; ``test/core/stages/test_point_servo.py``).  Bad input (a
shape that does not fit, NaN or inf, a depth ≤ 0) gives the stage's zero twist
with a reason; it never raises on data.
"""

from __future__ import annotations

import math

import numpy as np

from .control_features import FeatureSample
from .servo import ServoOutput, ServoStage
from ..cameras.base import CameraModel
from ..control.status import ServoStatus
from ..features.points import PointsXY

_mul, _add, _div, _matmul = np.multiply, np.add, np.divide, np.matmul
_isfinite = math.isfinite


def point_monomial_map(fu: float, fv: float, u0: float, v0: float) -> np.ndarray:
    """
    Return the ``12 × 14`` map ``M``: ``Φ M`` = one point's ``[x | L_x | y | L_y]`` rows.

    ``Φ`` is the outer product ``(u, v, 1) ⊗ (u, v, 1, ι)`` flattened (``ι = 1/Z``):
    ``(u², uv, u, uι, vu, v², v, vι, u, v, 1, ι)``, which holds every monomial
    the rows need, computed in one multiplication.  The rows of ``L`` are thesis
    2.1: ``L_x = (−ι, 0, xι, xy, −(1 + x²), y)``, ``L_y = (0, −ι, yι, 1 + y², −xy, −x)``,
    with ``x = (u − u0)/fu`` and ``y = (v − v0)/fv`` expanded in the monomials
    (each monomial is taken from one place of ``Φ``; its duplicates get 0).
    """
    a, b = 1.0 / fu, 1.0 / fv
    cx, cy = -u0 / fu, -v0 / fv               # x = a u + cx, y = b v + cy
    uu, uv, u, uiz, _vu, vv, v, viz, _u, _v, one, iz = range(12)
    M = np.zeros((12, 14))

    def put(col, terms):
        for row, coef in terms:
            M[row, col] += coef

    x = ((u, a), (one, cx))
    y = ((v, b), (one, cy))
    xy = ((uv, a * b), (u, a * cy), (v, b * cx), (one, cx * cy))
    xx = ((uu, a * a), (u, 2 * a * cx), (one, cx * cx))
    yy = ((vv, b * b), (v, 2 * b * cy), (one, cy * cy))
    put(0, x)                                  # x (the error column, less x*)
    put(1, ((iz, -1.0),))                      # L_x: −1/Z, 0, x/Z, xy, −(1 + x²), y
    put(3, ((uiz, a), (iz, cx)))
    put(4, xy)
    put(5, ((one, -1.0),) + tuple((r, -c) for r, c in xx))
    put(6, y)
    put(7, y)                                  # y (the error column, less y*)
    put(9, ((iz, -1.0),))                      # L_y: 0, −1/Z, y/Z, 1 + y², −xy, −x
    put(10, ((viz, b), (iz, cy)))
    put(11, ((one, 1.0),) + yy)
    put(12, tuple((r, -c) for r, c in xy))
    put(13, tuple((r, -c) for r, c in x))
    return M


def point_monomials(uv: np.ndarray, Z) -> np.ndarray:
    """``Φ`` (n × 12) of :func:`point_monomial_map` for pixel points ``uv`` and depths ``Z``."""
    uv = np.asarray(uv, dtype=float)
    b = np.concatenate([uv, np.ones((len(uv), 1)),
                        1.0 / np.broadcast_to(np.asarray(Z, dtype=float), (len(uv),))[:, None]],
                       axis=1)
    return (b[:, :3, None] * b[:, None, :]).reshape(len(uv), 12)


class PointServo:
    """``v = −λ L̂⁺ (s − s*)`` for ``n`` image points, straight from pixels and depths."""

    def __init__(self, camera: CameraModel, uv_star, Z_star, stage: ServoStage | None = None,
                 **stage_options):
        """
        Bind the camera and the desired points ``uv*`` (n × 2 px) with depths ``Z*``.

        ``stage``: a configured :class:`ServoStage` (its desired features are
        replaced; change its options with ``stage.configure`` at any time), or
        options to build one (``law``, ``lam``, limits …).  The camera must be
        a perspective camera (``point_xy`` is tied to the image plane).
        """
        if camera.name != 'perspective':
            raise ValueError(f'PointServo needs a perspective camera, got {camera.name!r}')
        self.camera = camera
        k = camera.intrinsics
        self._M = point_monomial_map(k.fu, k.fv, k.u0, k.v0)
        self.stage = stage if stage is not None else ServoStage(**stage_options)
        self.set_desired(uv_star, Z_star)

    def set_desired(self, uv_star, Z_star) -> None:
        """Set the desired points ``uv*`` (n × 2 px) and their depths ``Z*`` (n, or one)."""
        uv_star = np.asarray(uv_star, dtype=float)
        if uv_star.ndim != 2 or uv_star.shape[1] != 2 or uv_star.shape[0] < 1:
            raise ValueError(f'desired points must be (n, 2) pixels, got {uv_star.shape}')
        n = uv_star.shape[0]
        fam = PointsXY(n)
        s_star = fam.from_image(self.camera.pixel_to_metric(uv_star))
        L_star = fam.interaction_matrix(s_star, Z_star)
        self.stage.set_desired(FeatureSample(fam.labels(), s_star, L_star))
        self.n_points = n
        self._labels = fam.labels()
        self._b = np.ones((n, 4))                    # (u, v, 1, 1/Z) per point
        self._uv = self._b[:, :2]
        self._iz = self._b[:, 3]
        self._outer = (self._b[:, :3, None], self._b[:, None, :])
        self._phi3 = np.empty((n, 3, 4))
        self._phi = self._phi3.reshape(n, 12)
        self._shape = (n, 2)
        self._compose()

    def _compose(self) -> None:
        """Fold the law's ``L̂ = a L + B`` and ``−s*`` into the map and the offset."""
        st_ = self.stage
        d = st_.desired
        self._ok = d is not None and tuple(d.labels) == self._labels
        self._version = st_.version
        if not self._ok:               # the stage's desired features were replaced
            return
        n = self.n_points
        a, B = st_.gram_composition()
        self._Ma = self._M.copy()
        self._Ma[:, 1:7] *= a
        self._Ma[:, 8:14] *= a
        C = np.zeros((n, 14))
        C[:, 0], C[:, 7] = -d.s[0::2], -d.s[1::2]
        if B is not None:
            B3 = B.reshape(n, 2, 6)
            C[:, 1:7] += B3[:, 0]
            C[:, 8:14] += B3[:, 1]
        self._C = C
        self._work = st_.work_array().reshape(n, 14)

    def step(self, uv, Z) -> ServoOutput:
        """Twist for the points ``uv`` (n × 2 px) at depths ``Z`` (n, or one for all)."""
        if self.stage._version != self._version:     # options or desired changed
            self._compose()
        if not self._ok:
            return self._lost('the stage has other desired features than these points')
        uv = np.asarray(uv, dtype=float)
        if uv.shape != self._shape:
            return self._lost(f'points of shape {uv.shape}, expected {self._shape}')
        if type(Z) is not np.ndarray or Z.shape != (self.n_points,):
            Z = np.broadcast_to(np.asarray(Z, dtype=float), (self.n_points,)) \
                if np.size(Z) in (1, self.n_points) else None
            if Z is None:
                return self._lost('one depth per point (or one for all) expected')
        zl = Z.tolist()
        if not (min(zl) > 0.0 and _isfinite(sum(zl))):
            return self._lost('a depth is not > 0 (or is NaN or inf)')
        self._uv[...] = uv
        _div(1.0, Z, out=self._iz)
        _mul(*self._outer, out=self._phi3)
        _matmul(self._phi, self._Ma, out=self._work)
        _add(self._work, self._C, out=self._work)
        return self.stage.step_work(composed=True)

    def _lost(self, reason: str) -> ServoOutput:
        return ServoOutput(np.zeros(6), ServoStatus.FEATURES_LOST, float('nan'), float('nan'),
                           0, reason)
