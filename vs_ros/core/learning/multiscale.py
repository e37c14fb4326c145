"""
A bank of J⊕ learned at several perturbation scales, chosen by the error norm.

One constant J⊕ learned with large perturbations (paper §3.2: 50°, 1 m) is a
compromise over a large neighbourhood: its linearisation at the goal, ``J⊕ L*``, can
have eigenvalues near 0 (we measured 0.003 in twist space), so the last part of
the motion is very slow.  J⊕ learned with small perturbations tends to ``L*⁺``
(``J⊕ L* → I``).  :class:`MultiScaleInverse` keeps one J⊕ per scale with the median
norm of its training feature changes ``‖Δx‖`` and uses, for an error ``e``, the
finest J⊕ whose median training ``‖Δx‖`` is at least ``‖e‖`` (the coarsest one
beyond its range).  This is our design, not the paper's.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from .jplus import learn_pose_inverse, LearnedInverse


class MultiScaleInverse:
    """J⊕ matrices sorted from fine to coarse with their training error scales."""

    def __init__(self, inverses: Sequence[LearnedInverse], error_scales: Sequence[float]):
        if len(inverses) == 0 or len(inverses) != len(error_scales):
            raise ValueError('need one error scale per J⊕, and at least one J⊕')
        scales = np.asarray(error_scales, dtype=float)
        if not np.isfinite(scales).all() or np.any(scales <= 0):
            raise ValueError('error scales must be finite and > 0')
        shapes = {j.matrix.shape for j in inverses}
        kinds = {j.parameterisation for j in inverses}
        if len(shapes) != 1 or len(kinds) != 1:
            raise ValueError('all J⊕ must have the same shape and parameterisation')
        order = np.argsort(scales)
        self.inverses = [inverses[i] for i in order]
        self.error_scales = scales[order]
        self.parameterisation = inverses[0].parameterisation

    def index(self, error_norm: float) -> int:
        """Return the index of the J⊕ used for an error of norm ``error_norm``."""
        if not np.isfinite(error_norm) or error_norm < 0:
            raise ValueError(f'error norm must be finite and >= 0, got {error_norm}')
        i = int(np.searchsorted(self.error_scales, error_norm))
        return min(i, len(self.inverses) - 1)

    def select(self, error_norm: float) -> LearnedInverse:
        """Return the J⊕ used for an error of norm ``error_norm``."""
        return self.inverses[self.index(error_norm)]

    def apply(self, e: np.ndarray) -> np.ndarray:
        """``J⊕_k e`` with ``k`` chosen by ``‖e‖``."""
        e = np.asarray(e, dtype=float)
        return self.select(float(np.linalg.norm(e))).apply(e)


def learn_multiscale(feature_fn: Callable[[np.ndarray], np.ndarray], cTo_star: np.ndarray,
                     scales: Sequence[float] = (1.0, 0.4, 0.1, 0.02), *,
                     max_rotation: float = np.radians(50.0), max_translation: float = 1.0,
                     difference=None, n_samples: int = 1000, seed: int = 0,
                     **kwargs) -> MultiScaleInverse:
    """
    Learn J⊕ with amplitudes ``scale·(max_rotation, max_translation)`` for each scale.

    The error scale of each J⊕ is the median ``‖Δx‖`` of its own training samples,
    recomputed from ``feature_fn``.  Other keyword arguments go to
    :func:`~.jplus.learn_pose_inverse`.
    """
    inverses, err_scales = [], []
    for k, sc in enumerate(scales):
        if not sc > 0:
            raise ValueError(f'scales must be > 0, got {sc}')
        j = learn_pose_inverse(feature_fn, cTo_star, max_rotation=sc * max_rotation,
                               max_translation=sc * max_translation, difference=difference,
                               n_samples=n_samples, seed=seed + k, **kwargs)
        inverses.append(j)
        err_scales.append(float(j.metadata['median_feature_change']))
    return MultiScaleInverse(inverses, err_scales)
