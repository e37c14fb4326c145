"""
The learned inverse Jacobian ``J⊕ = Δθ Δx⁺`` (Lapresté, Jurie, Dhome, Chaumette, §2.1).

Draw N random increments ``Δθ_i`` around a point ``θ0``, measure
``Δx_i = f(θ0 + Δθ_i) − f(θ0)`` and solve ``A Δx = Δθ`` in the least-squares sense
(economy SVD, since ``Δx`` may be rank deficient; N ≥ m).  ``A = J⊕`` (n × m) is used
like a pseudo-inverse, ``Δθ = −λ J⊕ (x − x_c)`` (paper eq. 3), but it also absorbs
the "hidden" second-order parameters of f that ``rank(Δx) > n`` reveals (§2.2).

Arrays here hold one sample per **row**: ``d_params`` is (N, n), ``d_features`` is
(N, m); the paper stacks them as columns (n × N, m × N).

For camera poses (paper §3.2) two parameterisations are offered:

* ``'pose_params'`` – the paper's ``θ = (α, β, γ, t_x, t_y, t_z)`` with ``t = ct_o``
  (see :mod:`.pose_params`); J⊕ outputs an increment of θ, applied to θ;
* ``'twist'`` – a camera displacement ``ξ = (v, ω)`` with ``c = c*·exp(ξ)`` (i.e.
  ``oTc = oTc* exp(ξ^)``); J⊕ outputs a twist, applied as ``v = −λ J⊕ e``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
import json
import math
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .pose_params import PARAM_LABELS, params_from_pose, pose_from_params
from ..geometry.se3 import exp_se3

TWIST_LABELS = ('vx', 'vy', 'vz', 'wx', 'wy', 'wz')
DISTRIBUTIONS = ('uniform', 'normal')


class Parameterisation(str, Enum):
    """What the rows of J⊕ are increments of."""

    GENERIC = 'generic'
    POSE_PARAMS = 'pose_params'
    TWIST = 'twist'


@dataclass(frozen=True)
class LearnedInverse:
    """``J⊕`` (n × m) with what it was learned from."""

    matrix: np.ndarray
    singular_values: np.ndarray
    rank: int
    n_samples: int
    parameterisation: Parameterisation = Parameterisation.GENERIC
    feature_labels: tuple = ()
    param_labels: tuple = ()
    metadata: dict = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, int]:
        """``(n, m)``: parameters × features."""
        return self.matrix.shape

    def apply(self, e: np.ndarray) -> np.ndarray:
        """``J⊕ e``."""
        e = np.asarray(e, dtype=float)
        if e.shape != (self.matrix.shape[1],):
            raise ValueError(f'error of shape {e.shape} does not match J⊕ {self.matrix.shape}')
        if not np.isfinite(e).all():
            raise ValueError('error vector contains NaN or inf')
        return self.matrix @ e

    def save(self, path: str | Path) -> Path:
        """Write an ``.npz`` with the matrix, singular values and JSON metadata."""
        path = Path(path)
        if path.suffix != '.npz':
            path = path.with_suffix('.npz')
        meta = {'rank': self.rank, 'n_samples': self.n_samples,
                'parameterisation': self.parameterisation.value,
                'feature_labels': list(self.feature_labels),
                'param_labels': list(self.param_labels), 'metadata': self.metadata}
        np.savez(path, matrix=self.matrix, singular_values=self.singular_values,
                 meta=np.array(json.dumps(meta)))
        return path

    @classmethod
    def load(cls, path: str | Path) -> 'LearnedInverse':
        """Read what :meth:`save` wrote."""
        with np.load(Path(path), allow_pickle=False) as data:
            if not {'matrix', 'singular_values', 'meta'} <= set(data.files):
                raise ValueError(f'{path} is not a saved J⊕ (missing arrays)')
            meta = json.loads(str(data['meta']))
            return cls(np.array(data['matrix']), np.array(data['singular_values']),
                       int(meta['rank']), int(meta['n_samples']),
                       Parameterisation(meta['parameterisation']),
                       tuple(meta['feature_labels']), tuple(meta['param_labels']),
                       dict(meta['metadata']))


def _rng(seed) -> np.random.Generator:
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


def sample_perturbations(n_samples: int, amplitudes: Sequence[float], *,
                         distribution: str = 'uniform', seed=0) -> np.ndarray:
    """(N, n) random increments: per axis ``U(−a, a)`` or ``N(0, a²)`` (``distribution``)."""
    n_samples = int(n_samples)
    if n_samples < 1:
        raise ValueError(f'n_samples must be >= 1, got {n_samples}')
    a = np.asarray(amplitudes, dtype=float)
    if a.ndim != 1 or a.size == 0 or not np.isfinite(a).all() or np.any(a < 0):
        raise ValueError(f'amplitudes must be a non-empty vector of values >= 0, got {a}')
    rng = _rng(seed)
    if distribution == 'uniform':
        return rng.uniform(-1.0, 1.0, size=(n_samples, a.size)) * a
    if distribution == 'normal':
        return rng.standard_normal((n_samples, a.size)) * a
    raise ValueError(f'unknown distribution {distribution!r}; expected one of {DISTRIBUTIONS}')


def learn_from_samples(d_params: np.ndarray, d_features: np.ndarray, *,
                       rel_threshold: float = 1e-10,
                       parameterisation: Parameterisation | str = Parameterisation.GENERIC,
                       feature_labels: Sequence[str] = (), param_labels: Sequence[str] = (),
                       metadata: dict | None = None) -> LearnedInverse:
    """
    ``J⊕ = Δθ Δx⁺`` (paper §2.1) from recorded rows ``(Δθ_i, Δx_i)``.

    Works with samples recorded on a robot (no model needed, paper §4).  Singular
    values of ``Δx`` below ``rel_threshold·σ_max`` are dropped; ``rank`` counts the
    others.
    """
    dp = np.asarray(d_params, dtype=float)
    dx = np.asarray(d_features, dtype=float)
    if dp.ndim != 2 or dx.ndim != 2 or dp.shape[0] != dx.shape[0] or dp.shape[0] == 0:
        raise ValueError(f'need (N, n) and (N, m) sample arrays, got {dp.shape} and {dx.shape}')
    if not (np.isfinite(dp).all() and np.isfinite(dx).all()):
        raise ValueError('samples contain NaN or inf')
    if not 0 < rel_threshold < 1:
        raise ValueError(f'rel_threshold must be in (0, 1), got {rel_threshold}')
    # A Δx = Δθ  <=>  Δxᵀ Aᵀ = Δθᵀ (rows are samples here)
    At, _, rank, sv = np.linalg.lstsq(dx, dp, rcond=rel_threshold)
    if feature_labels and len(feature_labels) != dx.shape[1]:
        raise ValueError(f'{len(feature_labels)} feature labels for {dx.shape[1]} features')
    if param_labels and len(param_labels) != dp.shape[1]:
        raise ValueError(f'{len(param_labels)} parameter labels for {dp.shape[1]} parameters')
    return LearnedInverse(At.T.copy(), sv, int(rank), dp.shape[0],
                          Parameterisation(parameterisation), tuple(feature_labels),
                          tuple(param_labels), dict(metadata or {}))


def learn_inverse(f: Callable[[np.ndarray], np.ndarray], theta0: np.ndarray,
                  d_params: np.ndarray, *,
                  difference: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
                  **kwargs) -> LearnedInverse:
    """
    J⊕ of any ``f: Rⁿ → Rᵐ`` at ``theta0`` from the given increments (paper §2.1).

    ``difference(x, x0)`` replaces ``x − x0`` (e.g. to wrap angular features).
    Other keyword arguments go to :func:`learn_from_samples`.
    """
    theta0 = np.asarray(theta0, dtype=float)
    dp = np.asarray(d_params, dtype=float)
    if dp.ndim != 2 or dp.shape[1] != theta0.size:
        raise ValueError(f'increments must be (N, {theta0.size}), got {dp.shape}')
    diff = difference or np.subtract
    x0 = np.asarray(f(theta0), dtype=float)
    dx = np.array([diff(np.asarray(f(theta0 + d), dtype=float), x0) for d in dp])
    return learn_from_samples(dp, dx, **kwargs)


def perturbed_pose(cTo_star: np.ndarray, delta: np.ndarray,
                   parameterisation: Parameterisation | str, convention: str = 'paper'
                   ) -> np.ndarray:
    """``cTo`` after the increment ``delta`` from ``cTo_star`` in the given parameterisation."""
    p = Parameterisation(parameterisation)
    if p is Parameterisation.TWIST:
        # oTc = oTc* exp(ξ)  =>  cTo = exp(−ξ) cTo*
        return exp_se3(-np.asarray(delta, dtype=float)) @ cTo_star
    if p is Parameterisation.POSE_PARAMS:
        return pose_from_params(params_from_pose(cTo_star, convention) + delta, convention)
    raise ValueError('a pose perturbation needs the twist or pose_params parameterisation')


def learn_pose_inverse(feature_fn: Callable[[np.ndarray], np.ndarray], cTo_star: np.ndarray, *,
                       parameterisation: Parameterisation | str = Parameterisation.TWIST,
                       n_samples: int = 1000, max_rotation: float = math.radians(50.0),
                       max_translation: float = 1.0, distribution: str = 'uniform',
                       seed=0, convention: str = 'paper',
                       difference: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
                       feature_labels: Sequence[str] = (), skip_invalid: bool = True,
                       rel_threshold: float = 1e-10) -> LearnedInverse:
    """
    J⊕ for a camera pose (paper §3.2): ``feature_fn(cTo) → s`` sampled around ``cTo_star``.

    Defaults follow the paper: 1000 perturbations, ≤ 50° per rotation axis and ≤ 1 m
    per translation axis, uniform per axis, seeded.  Samples for which ``feature_fn``
    raises ``ValueError`` (e.g. a point behind the camera) are skipped when
    ``skip_invalid`` and counted in ``metadata['skipped']``.
    """
    p = Parameterisation(parameterisation)
    if p is Parameterisation.GENERIC:
        raise ValueError('choose the twist or pose_params parameterisation for a pose')
    if not max_rotation >= 0 or not max_translation >= 0:
        raise ValueError('perturbation amplitudes must be >= 0')
    cTo_star = np.asarray(cTo_star, dtype=float)
    if p is Parameterisation.TWIST:
        amps, labels = [max_translation] * 3 + [max_rotation] * 3, TWIST_LABELS
    else:
        amps, labels = [max_rotation] * 3 + [max_translation] * 3, PARAM_LABELS
    deltas = sample_perturbations(n_samples, amps, distribution=distribution, seed=seed)
    diff = difference or np.subtract
    s0 = np.asarray(feature_fn(cTo_star), dtype=float)
    rows_p, rows_x, skipped = [], [], 0
    for d in deltas:
        try:
            s = np.asarray(feature_fn(perturbed_pose(cTo_star, d, p, convention)), dtype=float)
        except ValueError:
            if not skip_invalid:
                raise
            skipped += 1
            continue
        rows_p.append(d)
        rows_x.append(diff(s, s0))
    if not rows_p:
        raise ValueError('every perturbation gave invalid features')
    meta = {'max_rotation': float(max_rotation), 'max_translation': float(max_translation),
            'distribution': distribution, 'seed': seed if isinstance(seed, int) else None,
            'convention': convention, 'skipped': skipped,
            'median_feature_change': float(np.median(np.linalg.norm(np.array(rows_x), axis=1)))}
    return learn_from_samples(np.array(rows_p), np.array(rows_x), rel_threshold=rel_threshold,
                              parameterisation=p, feature_labels=feature_labels,
                              param_labels=labels, metadata=meta)
