"""
Numerical interaction matrices by central finite differences.

``L[:, j] ≈ (s(oTc·exp(h e_j)) − s(oTc·exp(−h e_j))) / 2h``: the rate of the
feature under a unit camera twist component with the scene fixed (thesis
1.12).  Used by the tests to check every closed-form matrix, and usable from
a notebook to check a new feature.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..geometry.se3 import exp_se3


def numeric_interaction_matrix(feature_of_pose: Callable[[np.ndarray], np.ndarray],
                               oTc: np.ndarray, h: float = 1e-6,
                               difference: Callable[[np.ndarray, np.ndarray], np.ndarray]
                               | None = None) -> np.ndarray:
    """
    Central-difference ``∂s/∂v_c`` at camera pose ``oTc`` (k × 6).

    ``feature_of_pose`` maps a camera pose ``oTc`` (scene fixed) to ``s``;
    ``difference(a, b)`` defaults to ``a − b`` (pass an angle-wrapping one for
    angular components).
    """
    diff = difference or (lambda a, b: a - b)
    cols = []
    for j in range(6):
        xi = np.zeros(6)
        xi[j] = h
        sp = np.asarray(feature_of_pose(oTc @ exp_se3(xi)), dtype=float)
        sm = np.asarray(feature_of_pose(oTc @ exp_se3(-xi)), dtype=float)
        cols.append(diff(sp, sm) / (2.0 * h))
    return np.stack(cols, axis=-1)
