"""
A visual-servoing task object: pure computation, one call per control period.

Like ViSP's ``vpServo`` (and moveit_servo's status-reporting core) but free of any
middleware: :class:`VisualServoTask` holds the gain, the choice of ``L̂`` (thesis
1.15, 1.26–1.28) or a constant inverse such as a learned ``J⊕`` (paper eq. 3), the
controlled DOF, the velocity limits, an optional smooth start and a
:class:`~.monitor.ServoMonitor`; :meth:`VisualServoTask.compute` maps ``(e, L)`` to a
:class:`ServoResult`.

Subset of DOF: ``dof`` lists the twist components the robot can execute (e.g. the
unicycle's camera ``v_y`` and ``ω_z``, thesis 3.1); ``L̂`` is restricted to those
columns and the other components of the twist are zero.

Cost: a constant law (desired ``L̂``, or a given inverse) is factorised once; the
current, mean and blend laws need one small SVD per call.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from .gains import as_gain, Gain
from .laws import damped_pinv, InteractionChoice, select_interaction
from .monitor import MonitorConfig, ServoMonitor
from .saturation import saturation_factor, SmoothStart, TwistLimits
from .status import ServoStatus

TWIST_LABELS = ('vx', 'vy', 'vz', 'wx', 'wy', 'wz')


@dataclass(frozen=True)
class ServoResult:
    """One step of a task: the twist to send and its diagnostics."""

    twist: np.ndarray
    status: ServoStatus
    error_norm: float
    gain: float
    rank: int
    cond: float
    saturation: float


def parse_dof(dof) -> np.ndarray:
    """Return the sorted, unique indices of the controlled twist components."""
    if dof is None:
        return np.arange(6)
    items = [dof] if isinstance(dof, (str, int)) else list(dof)
    if isinstance(dof, np.ndarray) and dof.dtype == bool:
        if dof.shape != (6,):
            raise ValueError(f'a DOF mask must have 6 entries, got {dof.shape}')
        items = list(np.flatnonzero(dof))
    idx = []
    for d in items:
        if isinstance(d, str):
            if d not in TWIST_LABELS:
                raise ValueError(f'unknown DOF {d!r}; expected one of {TWIST_LABELS}')
            idx.append(TWIST_LABELS.index(d))
        else:
            i = int(d)
            if not 0 <= i < 6:
                raise ValueError(f'DOF index must be in [0, 6), got {d}')
            idx.append(i)
    out = np.unique(np.array(idx, dtype=int))
    if out.size == 0:
        raise ValueError('at least one DOF must be controlled')
    return out


class VisualServoTask:
    """
    ``v = −λ(‖e‖) C e`` with ``C = L̂⁺`` (a chosen ``L̂``) or a given constant inverse.

    Parameters: ``gain`` a number or a :class:`~.gains.Gain`; ``choice`` an
    :class:`~.laws.InteractionChoice`; ``L_star`` the desired ``L̂`` (needed by the
    desired, mean and blend laws); ``inverse`` a constant ``(n_dof × k)`` matrix used
    instead of ``L̂⁺`` (e.g. ``J⊕``); ``dof`` the controlled components; ``limits`` a
    :class:`~.saturation.TwistLimits`; ``smooth_start`` a :class:`SmoothStart` or its μ;
    ``monitor`` a :class:`~.monitor.ServoMonitor` or :class:`~.monitor.MonitorConfig`;
    ``rel_threshold`` the pseudo-inverse cut-off.
    """

    def __init__(self, gain: Gain | float = 0.2, choice: InteractionChoice | str = 'current',
                 *, L_star: np.ndarray | None = None, inverse: np.ndarray | None = None,
                 blend_k: float = 0.5, dof=None, limits: TwistLimits | None = None,
                 smooth_start: SmoothStart | float | None = None,
                 monitor: ServoMonitor | MonitorConfig | None = None,
                 rel_threshold: float = 1e-6):
        self.gain = as_gain(gain)
        self.choice = InteractionChoice(choice)
        if self.choice is InteractionChoice.BLEND and not 0.0 < blend_k <= 1.0:
            raise ValueError(f'blend_k must be in (0, 1], got {blend_k}')
        self.blend_k = float(blend_k)
        self.dof = parse_dof(dof)
        self._full = self.dof.size == 6
        self.limits = limits
        if smooth_start is not None and not isinstance(smooth_start, SmoothStart):
            smooth_start = SmoothStart(smooth_start)
        self.smooth_start = smooth_start
        if monitor is None:
            monitor = ServoMonitor(MonitorConfig(divergence_factor=None, min_depth=None))
        elif isinstance(monitor, MonitorConfig):
            monitor = ServoMonitor(monitor)
        self.monitor = monitor
        if not rel_threshold > 0:
            raise ValueError(f'rel_threshold must be > 0, got {rel_threshold}')
        self.rel_threshold = float(rel_threshold)
        self._L_star = None
        self._const = None          # (C, rank, cond) of a constant law
        self._inverse_given = False
        if L_star is not None:
            self.set_desired_interaction(L_star)
        if inverse is not None:
            self.set_inverse(inverse)
        self.reset()

    # -- configuration ---------------------------------------------------------------------
    def set_desired_interaction(self, L_star: np.ndarray) -> None:
        """Set ``L̂*`` (thesis 1.26); the desired law's pseudo-inverse is computed once here."""
        L_star = np.asarray(L_star, dtype=float)
        if L_star.ndim != 2 or L_star.shape[1] != 6:
            raise ValueError(f'L* must be k x 6, got {L_star.shape}')
        if not np.isfinite(L_star).all():
            raise ValueError('L* contains NaN or inf')
        self._L_star = L_star
        if self.choice is InteractionChoice.DESIRED and not self._inverse_given:
            p = damped_pinv(L_star[:, self.dof], self.rel_threshold)
            self._const = (p.pinv, p.rank, p.cond)

    def set_inverse(self, C: np.ndarray) -> None:
        """Use the constant inverse ``C`` (``n_dof × k``): ``v = −λ C e`` (paper eq. 3)."""
        C = np.asarray(C, dtype=float)
        if C.ndim != 2 or C.shape[0] != self.dof.size:
            raise ValueError(f'inverse must have {self.dof.size} rows, got {C.shape}')
        if not np.isfinite(C).all():
            raise ValueError('inverse contains NaN or inf')
        sv = np.linalg.svd(C, compute_uv=False)
        rank = int((sv > self.rel_threshold * sv[0]).sum()) if sv[0] > 0 else 0
        cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
        self._const = (C, rank, cond)
        self._inverse_given = True

    def reset(self) -> None:
        """Start a new task (monitor history and smooth start are cleared)."""
        self.iteration = 0
        self.monitor.reset()
        if self.smooth_start is not None:
            self.smooth_start.reset()

    # -- the step ------------------------------------------------------------------------
    def _fail(self, status: ServoStatus, e_norm: float) -> ServoResult:
        self.monitor.status = status
        return ServoResult(np.zeros(6), status, e_norm, 0.0, 0, math.inf, 0.0)

    def compute(self, e: np.ndarray, L: np.ndarray | None = None, *, t: float | None = None,
                depths: np.ndarray | None = None, in_view=None,
                features_valid: bool = True) -> ServoResult:
        """
        One control step from the error ``e = s − s*`` and (if the law needs it) ``L̂``.

        ``depths``/``in_view``/``features_valid`` are passed to the monitor; ``t`` is the
        time since the start of the task (for the smooth start and the time limit).
        Non-finite ``e`` or ``L̂`` give a zero twist with ``NUMERICAL_ERROR``.
        """
        e = np.asarray(e, dtype=float)
        if e.ndim != 1:
            raise ValueError(f'error must be a vector, got shape {e.shape}')
        self.iteration += 1
        e_norm = math.sqrt(float(e @ e))
        if not math.isfinite(e_norm):
            self.monitor.update(e_norm)
            return self._fail(ServoStatus.NUMERICAL_ERROR, e_norm)
        if self._const is not None:
            C, rank, cond = self._const
            if C.shape[1] != e.shape[0]:
                raise ValueError(f'error of size {e.shape[0]} does not match the law '
                                 f'({C.shape[1]} features)')
            u = C @ e
        else:
            Lh = self._interaction(e, L)
            if not np.isfinite(Lh).all():
                self.monitor.update(math.nan)
                return self._fail(ServoStatus.NUMERICAL_ERROR, e_norm)
            U, sv, Vt = np.linalg.svd(Lh, full_matrices=False)
            smin = float(sv[-1])
            cut = self.rel_threshold * float(sv[0])
            if smin > cut:          # full rank: the common case, no masking
                rank = sv.shape[0]
                u = Vt.T @ ((U.T @ e) / sv)
            else:
                keep = sv > cut
                rank = int(keep.sum())
                inv_sv = np.zeros_like(sv)
                inv_sv[keep] = 1.0 / sv[keep]
                u = Vt.T @ (inv_sv * (U.T @ e))
            cond = float(sv[0]) / smin if smin > 0 else math.inf
        lam = self.gain(e_norm)
        u *= -lam
        if self._full:
            twist = u
        else:
            twist = np.zeros(6)
            twist[self.dof] = u
        if self.smooth_start is not None:
            twist = self.smooth_start(twist, float(self.iteration - 1) if t is None else t)
        k = 1.0
        if self.limits is not None:
            k = saturation_factor(twist, self.limits.max_linear, self.limits.max_angular)
            if k < 1.0:
                twist = twist * k
        status = self.monitor.update(e_norm, time=t, depths=depths, in_view=in_view,
                                     features_valid=features_valid,
                                     rank_deficient=rank < self.dof.size)
        return ServoResult(twist, status, e_norm, lam, rank, cond, k)

    def _interaction(self, e: np.ndarray, L: np.ndarray | None) -> np.ndarray:
        choice = self.choice
        if choice is not InteractionChoice.CURRENT and self._L_star is None:
            raise ValueError(f'the {choice.value} law needs L* (set_desired_interaction)')
        if L is None:
            if choice is not InteractionChoice.DESIRED:
                raise ValueError(f'the {choice.value} law needs the current L')
        else:
            L = np.asarray(L, dtype=float)
            if L.shape != (e.shape[0], 6):
                raise ValueError(f'L must be {e.shape[0]} x 6, got {L.shape}')
        if choice is InteractionChoice.CURRENT:
            Lh = L
        elif choice is InteractionChoice.MEAN:
            Lh = 0.5 * (L + self._L_star)
        else:
            Lh = select_interaction(choice, L, self._L_star, self.blend_k)
        if Lh.shape[0] != e.shape[0]:
            raise ValueError(f'L̂ has {Lh.shape[0]} rows, error has {e.shape[0]}')
        return Lh if self._full else Lh[:, self.dof]
