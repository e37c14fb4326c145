"""Stage 3: control features → camera twist (what the ``controller`` node wraps).

``v_c = −λ L̂⁺ (s − s*)`` (thesis 1.15–1.16) with ``L̂`` current, desired,
mean or blend (1.26–1.28), norm-preserving saturation, and a status.  Any
problem with the input (lost features, wrong size, NaN, labels that differ
from the desired ones) yields a **zero twist** and a status saying why; the
stage never raises on bad data and never keeps state from a bad sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..control.laws import InteractionChoice, ibvs_twist, select_interaction
from ..control.saturation import saturate_twist
from ..control.status import ServoStatus
from .control_features import FeatureSample

ZERO = np.zeros(6)


@dataclass(frozen=True)
class ServoOutput:
    """One control step: the twist to send and why."""

    twist: np.ndarray
    status: ServoStatus
    error_norm: float
    cond: float
    rank: int
    reason: str = ''


class ServoStage:
    """A visual-servoing task on stacked features (ViSP ``vpServo`` in spirit)."""

    def __init__(self, law: str = 'current', lam: float = 0.2, blend_k: float = 0.5,
                 sv_threshold: float = 1e-6, max_linear: float = 0.0, max_angular: float = 0.0,
                 convergence_tolerance: float = 1e-5, stop_on_convergence: bool = False):
        self.desired: FeatureSample | None = None
        self.configure(law=law, lam=lam, blend_k=blend_k, sv_threshold=sv_threshold,
                       max_linear=max_linear, max_angular=max_angular,
                       convergence_tolerance=convergence_tolerance,
                       stop_on_convergence=stop_on_convergence)

    def configure(self, **kw) -> None:
        """Validate and apply options (all or nothing)."""
        cur = dict(getattr(self, '_opts', {}))
        cur.update(kw)
        law = InteractionChoice(cur['law'])
        for name in ('lam', 'convergence_tolerance', 'sv_threshold'):
            if not (np.isfinite(cur[name]) and cur[name] > 0):
                raise ValueError(f'{name} must be > 0, got {cur[name]}')
        if not 0.0 < cur['blend_k'] < 1.0 and law is InteractionChoice.BLEND:
            raise ValueError(f'blend_k must be in (0, 1), got {cur["blend_k"]}')
        for name in ('max_linear', 'max_angular'):
            if not (np.isfinite(cur[name]) and cur[name] >= 0):
                raise ValueError(f'{name} must be >= 0, got {cur[name]}')
        cur['law'] = law
        self._opts = cur

    def set_desired(self, sample: FeatureSample) -> None:
        """Set ``s*`` (and ``L*``), validated."""
        s = np.asarray(sample.s, dtype=float)
        L = np.asarray(sample.L, dtype=float)
        if s.ndim != 1 or s.size == 0 or L.shape != (s.size, 6):
            raise ValueError(f'desired features of shape {s.shape} with L {L.shape}')
        if not (np.isfinite(s).all() and np.isfinite(L).all()):
            raise ValueError('desired features contain NaN or inf')
        self.desired = FeatureSample(tuple(sample.labels), s.copy(), L.copy())

    def _zero(self, status: ServoStatus, reason: str, err: float = float('nan')) -> ServoOutput:
        return ServoOutput(ZERO.copy(), status, err, float('nan'), 0, reason)

    def step(self, sample: FeatureSample | None) -> ServoOutput:
        """Twist for the current features (zero twist with a reason on any problem)."""
        o = self._opts
        if self.desired is None:
            return self._zero(ServoStatus.FEATURES_LOST, 'no desired features yet')
        if sample is None:
            return self._zero(ServoStatus.FEATURES_LOST, 'features lost')
        d = self.desired
        s = np.asarray(sample.s, dtype=float)
        L = np.asarray(sample.L, dtype=float)
        if tuple(sample.labels) != d.labels:
            return self._zero(ServoStatus.FEATURES_LOST,
                              'feature labels differ from the desired features')
        if s.shape != d.s.shape or L.shape != d.L.shape:
            return self._zero(ServoStatus.FEATURES_LOST,
                              f'features of shape {s.shape}/{L.shape}, expected {d.s.shape}')
        if not (np.isfinite(s).all() and np.isfinite(L).all()):
            return self._zero(ServoStatus.FEATURES_LOST, 'features contain NaN or inf')
        e = s - d.s
        err = float(np.linalg.norm(e))
        if err < o['convergence_tolerance'] and o['stop_on_convergence']:
            return ServoOutput(ZERO.copy(), ServoStatus.CONVERGED, err, float('nan'), 0,
                               'converged')
        L_hat = select_interaction(o['law'], L, d.L, o['blend_k'])
        v, p = ibvs_twist(e, L_hat, o['lam'], o['sv_threshold'])
        if not np.isfinite(v).all():
            return self._zero(ServoStatus.NUMERICAL_ERROR, 'non-finite twist', err)
        v = saturate_twist(v, o['max_linear'] or None, o['max_angular'] or None)
        status = ServoStatus.CONVERGED if err < o['convergence_tolerance'] else ServoStatus.RUNNING
        if p.rank < min(L_hat.shape):
            status = ServoStatus.SINGULAR if status is ServoStatus.RUNNING else status
        return ServoOutput(v, status, err, p.cond, p.rank, status.value)
