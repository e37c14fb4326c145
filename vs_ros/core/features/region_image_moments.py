"""
Classical image-moment features of a planar region (perspective camera).

``s = (x_g, y_g, a_n, α, I_a, I_st)`` from the raw image moments ``m_ij`` of
the region (:mod:`.image_moments`), after Chaumette 2004 and Tahri–Chaumette
2005:

* the centroid ``x_g = m10/m00, y_g = m01/m00``, with
  ``L_g = (L_m10 − g L_m00)/m00`` (:func:`~.image_moments.centroid_interaction_matrix_2d`);
* the normalised area ``a_n = Z* √(a*/a)`` (``a = m00``; ``a*``, ``Z*`` the
  area and the plane's depth on the centroid ray at the desired pose), with
  ``L_an = −a_n L_m00/(2 m00)`` — ``[0, 0, −1, ., ., 0]`` at the desired pose
  when the plane is parallel to the image (Tahri–Chaumette 2005, eq. 22);
* the orientation ``α = ½ atan2(2μ11, μ20 − μ02)`` (Chaumette 2004, eq. 37;
  an angle), with ``L_α = ((μ20 − μ02) L_μ11 − μ11 (L_μ20 − L_μ02))/Δ``,
  ``Δ = (μ20 − μ02)² + 4μ11²``, through the centred-moment rows of thesis (2.91);
* the affine invariant ``I_a = (μ20μ02 − μ11²)/m00⁴`` (thesis 2.92, row 2.93
  ``[0, 0, ., ., ., 0]``) and Tahri's scale/translation invariant
  ``I_st = (μ20μ02 − μ11²)/Δ`` (quoted after thesis 2.91; zero ``v`` block
  when the plane is parallel to the image), which bring ``ω_x, ω_y``.

The first four control ``v_x, v_y, v_z, ω_z``; the two invariants make the
6 × 6 matrix full rank for a region without symmetry (the default non-convex
pentagon; a centrally symmetric region, e.g. a rectangle, leaves their ``ω``
rows degenerate at a fronto-parallel pose).  ``α`` is defined modulo π:
desired and current orientations must stay away from ``±π/2`` apart.

Estimates for ``L``: ``(m, n)``, the raw moments up to order 3 and the plane
``n·P = 1`` (``1/Z = A x + B y + C``).
"""

from __future__ import annotations

import numpy as np

from .base import Feature, FeatureError
from .image_moments import (affine_invariant, affine_invariant_interaction_matrix,
                            central_image_moments, central_moments_interaction,
                            centroid_interaction_matrix_2d, image_centroid,
                            image_moment_interaction_matrix, image_moments_interaction,
                            ImageMoments, planar_polygon_moments, REGION,
                            scale_translation_invariant,
                            scale_translation_invariant_interaction_matrix)

#: order of the raw image moments the features and their rows need
IMAGE_MOMENT_ORDER = 3


def orientation(m: ImageMoments) -> float:
    """``α = ½ atan2(2μ11, μ20 − μ02)`` (Chaumette 2004, eq. 37)."""
    mu = central_image_moments(m)
    return 0.5 * float(np.arctan2(2.0 * mu[(1, 1)], mu[(2, 0)] - mu[(0, 2)]))


def orientation_interaction_matrix(m: ImageMoments, Lmu: dict) -> np.ndarray:
    """``L_α = ((μ20 − μ02) L_μ11 − μ11 (L_μ20 − L_μ02))/((μ20 − μ02)² + 4μ11²)``."""
    mu = central_image_moments(m)
    d, b = mu[(2, 0)] - mu[(0, 2)], mu[(1, 1)]
    den = d * d + 4.0 * b * b
    if not den > 1e-300:
        raise FeatureError('isotropic second moments: the orientation is undefined')
    return (d * Lmu[(1, 1)] - b * (Lmu[(2, 0)] - Lmu[(0, 2)])) / den


class PlanarRegionImageMoments(Feature):
    """
    ``s = (x_g, y_g, a_n, α, I_a, I_st)`` of a planar region's perspective image; see the module.

    Geometry: the polygon's vertices (N, 3) in the camera frame.  ``a_n``
    needs the desired area and depth: :meth:`set_desired` first.
    """

    name = 'planar_region_image_moments'
    cameras = frozenset({'perspective'})

    def __init__(self):
        self._a_star: float | None = None
        self._z_star: float | None = None

    def labels(self) -> tuple[str, ...]:
        return ('x_g', 'y_g', 'a_n', 'alpha', 'I_a', 'I_st')

    def angular(self) -> np.ndarray:
        return np.array([False, False, False, True, False, False])

    def set_desired(self, m_star: ImageMoments, n_star) -> np.ndarray:
        """Fix ``a* = m00*`` and ``Z* = 1/(n*·(x_g*, y_g*, 1))``; return ``s*``."""
        g = image_centroid(m_star)
        inv_z = float(np.dot(np.asarray(n_star, dtype=float), [g[0], g[1], 1.0]))
        if not inv_z > 0:
            raise FeatureError('the desired plane is not in front of the camera')
        self._a_star, self._z_star = float(m_star[(0, 0)]), 1.0 / inv_z
        return self.from_moments(m_star)

    def from_moments(self, m: ImageMoments) -> np.ndarray:
        """Return the six features from the raw image moments (order >= 2)."""
        if self._a_star is None:
            raise FeatureError('a_n = Z*√(a*/a) needs set_desired() first')
        g = image_centroid(m)
        a_n = self._z_star * np.sqrt(self._a_star / m[(0, 0)])
        return np.array([g[0], g[1], a_n, orientation(m), affine_invariant(m),
                         scale_translation_invariant(m)])

    def from_geometry(self, geometry) -> np.ndarray:
        """From the polygon's camera-frame vertices (N, 3)."""
        return self.from_moments(planar_polygon_moments(geometry, 2))

    def interaction_matrix(self, s, estimates) -> np.ndarray:
        """Rows of the six features (6 × 6); ``estimates = (m, n)``, moments to order 3."""
        try:
            m, n = estimates
        except (TypeError, ValueError):
            raise FeatureError('estimates must be (moments up to order 3, n)') from None
        s = np.asarray(s, dtype=float)
        Lm = image_moments_interaction(m, n, REGION, 1)
        Lmu = central_moments_interaction(m, n, 2)
        L0 = image_moment_interaction_matrix(m, (0, 0), n, REGION)
        Lg = centroid_interaction_matrix_2d(m, Lm)
        return np.vstack([Lg, -0.5 * s[2] / m[(0, 0)] * L0,
                          orientation_interaction_matrix(m, Lmu),
                          affine_invariant_interaction_matrix(m, n),
                          scale_translation_invariant_interaction_matrix(m, Lmu)])
