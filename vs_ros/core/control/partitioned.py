"""
Partitioned image-based law for point features: the optical-axis DOF taken apart.

Corke & Hutchinson, "A new partitioned approach to image-based visual servo
control", IEEE T-RA 17(4), 2001 (CH2001): the rotation about and the
translation along the optical axis (``ω_z``, ``v_z``) are driven by two image
features of the whole constellation, the rest (``v_x, v_y, ω_x, ω_y``) by the
pseudo-inverse of the remaining four columns of ``L`` (CH2001 eq. 9,
``ṙ_xy = L_xy⁺ (ṡ − L_z ṙ_z)``).  Our two features, from the ``N`` points
``p_i = (x_i, y_i)`` and their desired positions ``q_i`` (normalised, thesis 2.1):

* ``θ`` — the rotation of the least-squares similarity that maps the desired
  constellation onto the current one, ``θ = atan2(Σ q̃_i × p̃_i, Σ q̃_i · p̃_i)``
  (``p̃ = p − p̄``; CH2001 use the angle of one segment), **unwrapped with
  memory**: ``θ_k = θ_{k−1} + wrap(θ_raw − θ_{k−1})``, so a run that starts at
  180° picks a direction once and keeps it, instead of a tie rule that flips
  with a 1 µm offset (issue 15);
* ``ln σ`` — ``σ² = Σ|p̃_i|²/N`` (CH2001 use the polygon area, eq. 13; both
  scale as ``1/Z``), error ``ln(σ/σ*)``.

Their interaction rows are the chain rule through the points' ``L``
(:func:`partition_rows`, checked against finite differences of the simulated
image in the tests): ``L_θ = ∂θ/∂s · L``, ``L_σ = ∂lnσ/∂s · L`` with
``∂θ/∂p_i = (D (−q̃_y, q̃_x) − C q̃)/(C² + D²)`` and ``∂lnσ/∂p_i = p̃_i/Σ|p̃|²``
(``C``, ``D`` the sums above).  For a fronto-parallel target they reduce to
CH2001's ``θ̇ = −ω_z`` and ``(ln σ)˙ = v_z/Z``.

The law (:class:`PartitionedLaw`):

1. ``(v_z, ω_z) = −λ A_z⁻¹ (ln σ/σ*, θ)``, ``A_z`` the ``(v_z, ω_z)`` columns of
   ``[L_σ; L_θ]`` (CH2001 eq. 12, 14 with the exact rows instead of
   ``θ̇ = −ω_z``);
2. the in-plane error is taken with respect to the desired image **rotated and
   scaled to the current** ``(θ, σ)`` about the principal point,
   ``e_xy = s − S(θ, σ/σ*) s*`` (``S`` the 2-D similarity applied to every
   point), so the large roll error is not fed to the four in-plane DOF (our
   variant; ``variant='ch2001'`` uses ``e = s − s*`` as CH2001 do);
3. ``ṙ_xy = L_xy⁺ (−λ e_xy + Ṡ s*_S − L_z ṙ_z)`` with ``Ṡ s*_S`` the image
   motion of the rotated desired points under the commanded ``(θ̇, σ̇)``
   (``= L_z ṙ_z`` for a fronto-parallel target, so only the coupling through
   the depth differences is left), CH2001 eq. 9.

No field-of-view term is needed on the issue-15 start set (docs/LARGE_ROTATION.md:
every frame keeps every point inside the 640×480 image); CH2001 §IV's boundary
potential is not implemented.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from .laws import pinv_solve

#: twist columns of the optical-axis DOF (v_z, ω_z) and of the others
Z_COLS = (2, 5)
XY_COLS = (0, 1, 3, 4)
VARIANTS = ('rotated', 'ch2001')
#: what the law takes: the normalised image points ``x0, y0, x1, y1, …`` (the scenario
#: schema refuses a family whose value is not, ``ControlFamily.image_points``)
TAKES = 'image_points'


def accepts_labels(labels) -> bool:
    """Return True when ``labels`` are point (x, y) features ``x0, y0, x1, y1, …`` (≥ 6)."""
    labels = tuple(labels)
    return len(labels) >= 6 and all(
        lb == f'{"xy"[i % 2]}{i // 2}' for i, lb in enumerate(labels))


def wrap_angle(a: float) -> float:
    """Return ``a`` wrapped to (−π, π]."""
    return math.pi - (math.pi - a) % (2.0 * math.pi)


def _points(s: np.ndarray) -> np.ndarray:
    s = np.asarray(s, dtype=float)
    if s.ndim != 1 or s.size < 4 or s.size % 2:
        raise ValueError(f'the partitioned law needs (x, y) of at least 2 points, got {s.shape}')
    return s.reshape(-1, 2)


def similarity_angle_scale(s: np.ndarray, s_star: np.ndarray):
    """
    Return ``(θ, ln(σ/σ*), ∂θ/∂s, ∂lnσ/∂s)`` of points ``s`` against ``s*`` (module docstring).

    ``θ`` is in (−π, π] (no memory here).  Raises ``ValueError`` when the
    constellation has collapsed (``σ = 0`` or no defined rotation).
    """
    p, q = _points(s), _points(s_star)
    if p.shape != q.shape:
        raise ValueError(f'{p.shape[0]} points against {q.shape[0]} desired points')
    pt, qt = p - p.mean(axis=0), q - q.mean(axis=0)
    C = float(np.sum(qt[:, 0] * pt[:, 1] - qt[:, 1] * pt[:, 0]))
    D = float(np.sum(qt * pt))
    r2, r2s = float(np.sum(pt * pt)), float(np.sum(qt * qt))
    n2 = C * C + D * D
    if not (r2 > 0 and r2s > 0 and n2 > 1e-30 * r2 * r2s):
        raise ValueError('the points have collapsed: no rotation or scale is defined')
    theta = math.atan2(C, D)
    dC = np.stack([-qt[:, 1], qt[:, 0]], axis=1)
    g_theta = (D * dC - C * qt) / n2
    g_sigma = pt / r2
    return theta, 0.5 * math.log(r2 / r2s), g_theta.reshape(-1), g_sigma.reshape(-1)


def partition_rows(s: np.ndarray, s_star: np.ndarray, L: np.ndarray) -> np.ndarray:
    """Return the 2 × 6 interaction rows ``[L_σ; L_θ]`` of ``(ln σ, θ)`` (chain rule through L)."""
    _, _, g_t, g_s = similarity_angle_scale(s, s_star)
    L = np.asarray(L, dtype=float)
    return np.stack([g_s @ L, g_t @ L])


def similarity_apply(s_star: np.ndarray, theta: float, log_scale: float) -> np.ndarray:
    """``S(θ, e^{log_scale}) s*``: every desired point rotated by θ and scaled about the origin."""
    q = _points(s_star)
    c, sn = math.cos(theta), math.sin(theta)
    k = math.exp(log_scale)
    return (k * (q @ np.array([[c, sn], [-sn, c]]))).reshape(-1)


@dataclass
class PartitionedInfo:
    """Diagnostics of one step: unwrapped θ, ln(σ/σ*), in-plane error norm."""

    theta: float
    log_scale: float
    error_xy: float


class PartitionedLaw:
    """
    The partitioned law of the module docstring, with its angle memory.

    One law object per run: :meth:`reset` forgets the unwrapped angle (a new run, lost
    features, new ``s*``).
    """

    def __init__(self, s_star: np.ndarray, lam: float = 0.2, variant: str = 'rotated',
                 sv_threshold: float = 1e-6):
        """Fix ``s*`` (x, y per point), the gain and the variant (module docstring)."""
        if variant not in VARIANTS:
            raise ValueError(f'variant must be one of {VARIANTS}, got {variant!r}')
        if not (math.isfinite(lam) and lam > 0):
            raise ValueError(f'lambda must be > 0, got {lam}')
        self.s_star = np.array(_points(s_star).reshape(-1))
        self.lam = float(lam)
        self.variant = variant
        self.sv_threshold = float(sv_threshold)
        self.reset()

    def reset(self) -> None:
        """Forget the unwrapped angle (the next step wraps θ to (−π, π] afresh)."""
        self.theta = None

    def unwrap(self, theta_raw: float) -> float:
        """Return θ continued from the previous step (memory), and remember it."""
        if self.theta is None:
            self.theta = theta_raw
        else:
            self.theta = self.theta + wrap_angle(theta_raw - self.theta)
        return self.theta

    def twist(self, s: np.ndarray, L: np.ndarray):
        """Return ``(v (6,), rank, PartitionedInfo)`` for features ``s`` and their ``L``."""
        s = np.asarray(s, dtype=float)
        L = np.asarray(L, dtype=float)
        if L.shape != (s.size, 6):
            raise ValueError(f'L of shape {L.shape} for {s.size} features')
        theta_raw, log_k, g_t, g_s = similarity_angle_scale(s, self.s_star)
        theta = self.unwrap(theta_raw)
        lam = self.lam
        rows = np.stack([g_s @ L, g_t @ L])             # [L_σ; L_θ]
        A = rows[:, Z_COLS]
        rate = -lam * np.array([log_k, theta])          # commanded (ln σ, θ) rates
        try:
            u_z = np.linalg.solve(A, rate)
        except np.linalg.LinAlgError:
            u_z = np.array([np.nan, np.nan])
        if not np.isfinite(u_z).all() or abs(np.linalg.det(A)) < 1e-12:
            u_z = np.array([-lam * log_k / max(abs(A[0, 0]), 1e-6), lam * theta])  # CH2001
        Lz, Lxy = L[:, Z_COLS], L[:, XY_COLS]
        if self.variant == 'ch2001':
            e_xy = s - self.s_star
            target = -lam * e_xy - Lz @ u_z
        else:
            target_pts = similarity_apply(self.s_star, theta, log_k).reshape(-1, 2)
            e_xy = s - target_pts.reshape(-1)
            # image motion of S s* under the commanded (θ̇, (ln σ)˙): θ̇ J q + (ln σ)˙ q
            d_t, d_s = rate[1], rate[0]
            q_dot = d_s * target_pts + d_t * np.stack([-target_pts[:, 1], target_pts[:, 0]], 1)
            target = -lam * e_xy + q_dot.reshape(-1) - Lz @ u_z
        u_xy, rank, _ = pinv_solve(Lxy, target, self.sv_threshold, 'fro')
        v = np.zeros(6)
        v[list(Z_COLS)] = u_z
        v[list(XY_COLS)] = u_xy
        return v, rank + 2, PartitionedInfo(theta, log_k, float(np.linalg.norm(e_xy)))
