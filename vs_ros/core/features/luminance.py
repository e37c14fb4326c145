"""
Dense photometric features: the image intensities themselves (Collewet & Marchand, T-RO 2011).

* :class:`Luminance` is ViSP's ``vpFeatureLuminance``: ``s = I(u, v)`` at every
  pixel more than ``border`` (10) pixels from the image edge, row-major;
  ``e = I − I*``; a constant depth ``Z``; the image gradient by ViSP's 7-tap
  derivative filter (:func:`derivative_x`), in normalised units
  (``I_x = p_x ∂I/∂u``, ``I_y = p_y ∂I/∂v``) and the row (Collewet & Marchand
  eq. 13, ``L_I = −∇Iᵀ L_x``)::

      [I_x/Z, I_y/Z, −(x I_x + y I_y)/Z, −xy I_x − (1 + y²) I_y, (1 + x²) I_x + xy I_y,
       x I_y − y I_x]

* :class:`LuminanceSpherical` is the pure-spherical representation of Caron,
  Marchand & Mouaddib (Autonomous Robots 2013, PhOVS ``CFeatureLuminanceOmni``):
  the intensity at each pixel is the intensity ``I_S(X_S)`` of the sphere point
  ``X_S`` the camera model lifts it to, and its row is (their eq. 18)::

      [−∇I_Sᵀ (X_S X_Sᵀ − I)/ρ,   −(∇I_S × X_S)ᵀ]

  with ``ρ`` the distance to the scene point (constant, as ViSP's Z).  This
  follows from ``İ_S = ∇I_S · Ẋ_S`` and the sphere point's motion
  ``Ẋ_S = (X_S X_Sᵀ − I) v/ρ + X_S × ω`` (thesis 2.11) with a minus sign
  because the feature is the intensity *at a fixed sphere point* while the
  scene moves (brightness constancy: ``∂I_S/∂t = −∇I_S · Ẋ_S``).

  **The gradient on the sphere** comes from the image gradient through the
  camera model: ``I_S(P) = I(π(P))`` for every ``P`` on the ray, with ``π`` the
  model's projection to metric image coordinates (``project_metric``), so
  ``∇I_S(X_S) = J_π(X_S)ᵀ (I_x, I_y)`` with ``J_π = ∂(x, y)/∂P`` at ``P = X_S``
  (``project_metric_jacobian``).  ``π`` is homogeneous of degree 0 (a central
  camera sees a ray, not a point), so ``J_π X_S = 0``: the gradient is tangent
  to the sphere with no projection step, and the same code serves the
  perspective, unified (catadioptric) and fish-eye models.  For the
  perspective model with ``ρ = Z ‖(x, y, 1)‖`` the row is exactly
  :class:`Luminance`'s (tested).

Both rows are linear in the gradient: ``L = I_x A + I_y B`` with per-pixel rows
``A``, ``B`` (``N × 6``) that depend only on the camera and the depth, so they
are built once per camera and a frame costs two multiply-adds over the pixels.
The controller needs only the reduced system ``(MᵀM, Mᵀe)`` of the matrix it
inverts (:func:`normal_system`): 44 numbers instead of ``N × 7``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Feature, FeatureError

__all__ = ['VISP_DERIVATIVE', 'DEFAULT_BORDER', 'derivative_x', 'derivative_y',
           'DenseSample', 'Luminance', 'LuminanceSpherical', 'normal_system']

#: ViSP's 7-tap derivative filter (vpImageFilter::derivativeFilterX): the weights of
#: ``I[c+k] − I[c−k]`` for k = 1, 2, 3 and their divisor
VISP_DERIVATIVE = ((2047.0, 913.0, 112.0), 8418.0)
#: vpFeatureLuminance::DEFAULT_BORDER
DEFAULT_BORDER = 10
#: half-width of the derivative filter (pixels it reads on each side)
FILTER_REACH = 3


def _gray(image) -> np.ndarray:
    """Validate a 2-D finite grey image and return it as float64."""
    a = np.asarray(image)
    if a.ndim != 2:
        raise FeatureError(f'luminance features need a 2-D grey image, got shape {a.shape}')
    a = a.astype(float, copy=False)
    if not np.isfinite(a).all():
        raise FeatureError('the image contains NaN or inf')
    return a


def derivative_x(image) -> np.ndarray:
    """
    Return ``∂I/∂u`` by ViSP's filter, ``(2047 ΔI₁ + 913 ΔI₂ + 112 ΔI₃)/8418``.

    ``ΔIₖ = I[c+k] − I[c−k]``.
    Same arithmetic as ``vpImageFilter::derivativeFilterX``; the three columns
    on each side, which the filter cannot reach, are 0.
    """
    I = _gray(image)  # noqa: E741
    (a, b, c), d = VISP_DERIVATIVE
    out = np.zeros_like(I)
    W = I.shape[1]
    if W > 2 * FILTER_REACH:
        out[:, 3:-3] = (a * (I[:, 4:W - 2] - I[:, 2:W - 4]) + b * (I[:, 5:W - 1] - I[:, 1:W - 5])
                        + c * (I[:, 6:] - I[:, :W - 6])) / d
    return out


def derivative_y(image) -> np.ndarray:
    """Return ``∂I/∂v`` by ViSP's filter (``derivativeFilterY``): :func:`derivative_x` on rows."""
    return derivative_x(_gray(image).T).T


def normal_system(M: np.ndarray, e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(MᵀM, Mᵀe)``: the 6×6 and 6-vector a Gauss–Newton / LM law needs (Collewet eq. 17)."""
    M = np.asarray(M, dtype=float)
    e = np.asarray(e, dtype=float)
    if M.ndim != 2 or M.shape[1] != 6 or e.shape != (M.shape[0],):
        raise FeatureError(f'normal_system: M {M.shape} and e {e.shape} do not match')
    return M.T @ M, M.T @ e


@dataclass(frozen=True)
class DenseSample:
    """One image's dense feature: ``s`` (N,) and the normalised gradients ``Ix``, ``Iy`` (N,)."""

    s: np.ndarray
    Ix: np.ndarray
    Iy: np.ndarray


class _Dense(Feature):
    """Intensities at a fixed set of pixels; ``L = I_x A + I_y B`` (module docstring)."""

    def __init__(self, camera, depth: float = 1.0, border: int = DEFAULT_BORDER):
        if camera.name not in self.cameras:
            raise FeatureError(f'{self.name} does not support the {camera.name} camera '
                               f'(supported: {sorted(self.cameras)})')
        border = int(border)
        if border < FILTER_REACH:
            raise ValueError(f'border must be >= {FILTER_REACH} (the filter reach), got {border}')
        self.camera = camera
        self.border = border
        k = camera.intrinsics
        self.height, self.width = int(k.height), int(k.width)
        if self.height <= 2 * border or self.width <= 2 * border:
            raise FeatureError(f'a {self.width}x{self.height} image has no pixel '
                               f'{border} px from its border')
        self.mask = self._pixel_mask()
        self.index = np.flatnonzero(self.mask.reshape(-1))
        if self.index.size == 0:
            raise FeatureError(f'{self.name}: no usable pixel in this image')
        rows, cols = np.divmod(self.index, self.width)
        self.uv = np.stack([cols, rows], axis=1).astype(float)
        self._labels = None
        self.set_depth(depth)

    def _pixel_mask(self) -> np.ndarray:
        """Pixels ``border`` px inside the image (ViSP's interior)."""
        m = np.zeros((self.height, self.width), bool)
        b = self.border
        m[b:self.height - b, b:self.width - b] = True
        return m

    def set_depth(self, depth) -> None:
        """Set the depth (scalar, or one per pixel) and rebuild the rows ``A``, ``B``."""
        d = np.asarray(depth, dtype=float)
        if d.ndim == 0:
            d = np.full(self.index.size, float(d))
        if d.shape != (self.index.size,) or not np.all((d > 0) & np.isfinite(d)):
            raise FeatureError(f'{self.name}: depth must be finite and > 0 (a scalar or one '
                               f'per pixel, {self.index.size}), got shape {d.shape}')
        self.depth = d
        self.A, self.B = self._rows(d)

    def labels(self) -> tuple[str, ...]:
        """``I<row>_<col>`` per pixel (built on first use: 66 000 strings at 320×240)."""
        if self._labels is None:
            self._labels = tuple(f'I{int(v)}_{int(u)}' for u, v in self.uv)
        return self._labels

    @property
    def size(self) -> int:
        """Return the number of pixels in ``s``."""
        return int(self.index.size)

    def _check(self, image) -> np.ndarray:
        I = _gray(image)  # noqa: E741
        if I.shape != (self.height, self.width):
            raise FeatureError(f'{self.name}: image is {I.shape[1]}x{I.shape[0]}, the camera '
                               f'is {self.width}x{self.height}')
        return I

    def from_image(self, image) -> np.ndarray:
        """``s``: the intensities at the feature's pixels (row-major)."""
        return self._check(image).reshape(-1)[self.index]

    def from_geometry(self, image) -> np.ndarray:
        """Return :meth:`from_image` (a dense feature's geometry is its image)."""
        return self.from_image(image)

    def sample(self, image) -> DenseSample:
        """``s`` and the normalised gradients (``p_x ∂I/∂u``, ``p_y ∂I/∂v``) at the pixels."""
        I = self._check(image)  # noqa: E741
        k = self.camera.intrinsics
        gx = derivative_x(I).reshape(-1)[self.index]
        gy = derivative_y(I).reshape(-1)[self.index]
        return DenseSample(I.reshape(-1)[self.index], k.fu * gx, k.fv * gy)

    def interaction_matrix(self, s, estimates=None) -> np.ndarray:
        """``L`` (N × 6) from a :class:`DenseSample` (``s`` itself does not fix ``L``)."""
        if not isinstance(s, DenseSample):
            raise FeatureError(f'{self.name}: the interaction matrix needs the image gradients '
                               f'(pass sample(image))')
        if s.Ix.shape != (self.size,) or s.Iy.shape != (self.size,):
            raise FeatureError(f'{self.name}: sample has {s.Ix.shape}, expected ({self.size},)')
        L = s.Ix[:, None] * self.A
        L += s.Iy[:, None] * self.B
        return L

    def error(self, s, s_star) -> np.ndarray:
        """``e = I − I*`` (vpFeatureLuminance::error)."""
        a = s.s if isinstance(s, DenseSample) else np.asarray(s, dtype=float)
        b = s_star.s if isinstance(s_star, DenseSample) else np.asarray(s_star, dtype=float)
        if a.shape != (self.size,) or b.shape != (self.size,):
            raise FeatureError(f'{self.name}: s {a.shape} and s* {b.shape}, expected '
                               f'({self.size},)')
        return a - b


class Luminance(_Dense):
    """ViSP's ``vpFeatureLuminance`` (Collewet & Marchand 2011, eq. 13): image-plane rows."""

    name = 'luminance'
    cameras = frozenset({'perspective'})

    def _rows(self, Z: np.ndarray):
        m = self.camera.pixel_to_metric(self.uv)
        x, y = m[:, 0], m[:, 1]
        iz = 1.0 / Z
        A = np.stack([iz, np.zeros_like(x), -x * iz, -x * y, 1.0 + x * x, -y], axis=1)
        B = np.stack([np.zeros_like(x), iz, -y * iz, -(1.0 + y * y), x * y, x], axis=1)
        return A, B


class LuminanceSpherical(_Dense):
    """
    Caron et al. 2013's pure-spherical photometric feature, through any camera model.

    Pixels are those ``border`` px inside the image whose filter window
    (±3 px) lifts entirely (the fish-eye's and the catadioptric's imaged
    region); ``depth`` is the constant distance ``ρ`` to the scene.
    """

    name = 'luminance_spherical'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def _pixel_mask(self) -> np.ndarray:
        m = super()._pixel_mask()
        jj, ii = np.meshgrid(np.arange(self.width, dtype=float),
                             np.arange(self.height, dtype=float))
        ok = np.asarray(self.camera.can_lift(np.stack([jj, ii], axis=-1)), bool)
        r = FILTER_REACH + 1
        # the whole filter window (and one more pixel) must be imaged: erode the mask
        grow = ~ok
        bad = grow.copy()
        for di in range(-r, r + 1):
            for dj in range(-r, r + 1):
                bad |= np.roll(np.roll(grow, di, axis=0), dj, axis=1)
        return m & ~bad

    def _rows(self, rho: np.ndarray):
        cam = self.camera
        Xs = cam.lift(self.uv)                                  # (N, 3) unit
        J = cam.project_metric_jacobian(Xs)                     # (N, 2, 3): ∂(x, y)/∂P
        out = []
        for g in (J[:, 0, :], J[:, 1, :]):                      # ∇I_S per unit I_x, I_y
            # translation: −gᵀ (X Xᵀ − I)/ρ = (g − (g·X) X)/ρ
            gx = np.einsum('ij,ij->i', g, Xs)
            trans = (g - gx[:, None] * Xs) / rho[:, None]
            rot = -np.cross(g, Xs)
            out.append(np.concatenate([trans, rot], axis=1))
        return out[0], out[1]
