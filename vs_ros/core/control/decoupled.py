"""
The thesis's decoupled laws, written on the ``L̂`` and ``e`` arrays (thesis ch. 3).

For a square, block-triangular ``L̂`` the law ``v_c = −λ L̂⁻¹ e`` (1.16) is solved
by block substitution instead of a pseudo-inverse; the point, point-cloud and
marked-sphere laws are instances:

* lower triangular ``[[A, 0], [C, D]]`` (thesis 3.1, 3.4): ``A u₁ = −λ e₁``,
  ``D u₂ = −λ e₂ − C u₁``; with ``D = −I`` this is ``u₂ = C u₁ + λ e₂``, i.e. laws
  (3.2) and (3.5)/(3.7);
* upper triangular ``[[A, B], [0, D]]`` (thesis 3.14): ``D u₂ = −λ e₂``,
  ``A u₁ = −λ e₁ − B u₂``.

The sphere law (3.9) is the closed form of ``−λ L̂⁺ e`` for ``L̂ = [−I₃/R̂, [s]×]``.
"""

from __future__ import annotations

import numpy as np

from ..geometry.se3 import L_omega, skew
from ..geometry.vectors import cross


class SingularLaw(ValueError):
    """The decoupled law is undefined here (a diagonal block is singular)."""


def _check_gain(lam: float) -> float:
    lam = float(lam)
    if not np.isfinite(lam) or lam <= 0:
        raise ValueError(f'gain must be finite and > 0, got {lam}')
    return lam


def _square_system(L_hat, e, n_top):
    L = np.asarray(L_hat, dtype=float)
    e = np.asarray(e, dtype=float)
    if L.ndim != 2 or L.shape[0] != L.shape[1]:
        raise ValueError(f'a triangular law needs a square L̂, got {L.shape}')
    if e.shape != (L.shape[0],):
        raise ValueError(f'error of shape {e.shape} does not match L̂ {L.shape}')
    if not (np.isfinite(L).all() and np.isfinite(e).all()):
        raise ValueError('L̂ or e contains NaN or inf')
    n_top = int(n_top)
    if not 0 < n_top < L.shape[0]:
        raise ValueError(f'n_top must be in (0, {L.shape[0]}), got {n_top}')
    return L, e, n_top


def _check_zero_block(block: np.ndarray, L: np.ndarray, tol: float, which: str) -> None:
    scale = max(float(np.abs(L).max()), 1.0)
    if block.size and float(np.abs(block).max()) > tol * scale:
        raise ValueError(f'L̂ is not block {which} triangular (off block max '
                         f'{float(np.abs(block).max()):.3g})')


def _solve(A: np.ndarray, b: np.ndarray, what: str) -> np.ndarray:
    try:
        x = np.linalg.solve(A, b)
    except np.linalg.LinAlgError as exc:
        raise SingularLaw(f'{what} block of L̂ is singular') from exc
    if not np.isfinite(x).all():
        raise SingularLaw(f'{what} block of L̂ is singular')
    return x


def lower_triangular_twist(L_hat: np.ndarray, e: np.ndarray, n_top: int, lam: float,
                           tol: float = 1e-9) -> np.ndarray:
    """
    ``−λ L̂⁻¹ e`` for ``L̂ = [[A, 0], [C, D]]``, ``A`` of size ``n_top`` (thesis 3.2, 3.5).

    Raises ``ValueError`` if the upper-right block is not zero (relative ``tol``).
    """
    lam = _check_gain(lam)
    L, e, n = _square_system(L_hat, e, n_top)
    _check_zero_block(L[:n, n:], L, tol, 'lower')
    u1 = _solve(L[:n, :n], -lam * e[:n], 'upper-left')
    u2 = _solve(L[n:, n:], -lam * e[n:] - L[n:, :n] @ u1, 'lower-right')
    return np.concatenate([u1, u2])


def upper_triangular_twist(L_hat: np.ndarray, e: np.ndarray, n_top: int, lam: float,
                           tol: float = 1e-9) -> np.ndarray:
    """``−λ L̂⁻¹ e`` for ``L̂ = [[A, B], [0, D]]``, ``A`` of size ``n_top`` (thesis 3.14)."""
    lam = _check_gain(lam)
    L, e, n = _square_system(L_hat, e, n_top)
    _check_zero_block(L[n:, :n], L, tol, 'upper')
    u2 = _solve(L[n:, n:], -lam * e[n:], 'lower-right')
    u1 = _solve(L[:n, :n], -lam * e[:n] - L[:n, n:] @ u2, 'upper-left')
    return np.concatenate([u1, u2])


def unicycle_point_interaction(phi: float, theta: float, P_norm: float) -> np.ndarray:
    """Thesis 3.1: the ``(v_y, ω_z)`` columns of (2.15) for ``s = (φ, θ)``."""
    if not P_norm > 0:
        raise ValueError(f'point distance estimate must be > 0, got {P_norm}')
    l_v = -np.sin(theta) * np.cos(phi) / P_norm
    sphi = np.sin(phi)
    if abs(sphi) < 1e-12:
        raise SingularLaw('s = (φ, θ) is singular at the pole (sin φ = 0)')
    l_wv = -np.cos(theta) / (P_norm * sphi)
    return np.array([[l_v, 0.0], [l_wv, -1.0]])


def unicycle_point_twist(phi: float, theta: float, phi_star: float, theta_star: float,
                         P_norm_hat: float, lam: float) -> np.ndarray:
    """
    Thesis 3.2: ``v_y = −(λ/l_v)(φ − φ*)``, ``ω_z = l_ωv v_y + λ(θ − θ*)``.

    Returns ``(v_y, ω_z)``.

    ``θ − θ*`` is wrapped to (−π, π].  Undefined where ``l_v = 0`` (``sin θ cos φ = 0``).
    """
    lam = _check_gain(lam)
    L = unicycle_point_interaction(phi, theta, P_norm_hat)
    if abs(L[0, 0]) < 1e-12:
        raise SingularLaw('l_v = 0: φ cannot be controlled by v_y here (sin θ cos φ = 0)')
    d_theta = float(np.angle(np.exp(1j * (theta - theta_star))))
    e = np.array([phi - phi_star, d_theta])
    return lower_triangular_twist(L, e, 1, lam)


def point_cloud_twist(L_v: np.ndarray, L_wv: np.ndarray, e_t: np.ndarray, zeta: np.ndarray,
                      lam: float) -> np.ndarray:
    """
    Thesis 3.5/3.7: ``v = −λ L̂_v⁻¹ (s_nt − s_nt*)``, ``ω = L̂_ωv v + λ ζ``; returns ``(v, ω)``.

    ``L_v`` (3×3) and ``L_wv`` (3×3) are the blocks of (3.4), ``e_t = (r, d01, d02) −
    (r*, d01*, d02*)``, ``ζ`` the θu of ``V V*ᵀ`` (its desired value is 0).
    """
    L_v = np.asarray(L_v, dtype=float)
    L_wv = np.asarray(L_wv, dtype=float)
    if L_v.shape != (3, 3) or L_wv.shape != (3, 3):
        raise ValueError(f'L_v and L_wv must be 3x3, got {L_v.shape} and {L_wv.shape}')
    L = np.zeros((6, 6))
    L[:3, :3] = L_v
    L[3:, :3] = L_wv
    L[3:, 3:] = -np.eye(3)
    e = np.concatenate([np.asarray(e_t, dtype=float).reshape(3),
                        np.asarray(zeta, dtype=float).reshape(3)])
    return lower_triangular_twist(L, e, 3, lam)


def sphere_twist(s: np.ndarray, s_star: np.ndarray, R_hat: float, lam: float) -> np.ndarray:
    """
    Thesis 3.9, ``−λ L̂⁺ e`` for ``s = s_n1 = cO/R`` and ``L̂ = [−I₃/R̂, [s]×]`` (2.52).

    ``v = λ (R̂ r²/(r² + R̂²)) (R̂² s sᵀ + I₃) e``, ``ω = λ (R̂² r²/(r² + R̂²)) [s]× e``,
    ``r = 1/‖s‖``, ``e = s − s*``.
    """
    lam = _check_gain(lam)
    s = np.asarray(s, dtype=float).reshape(3)
    e = s - np.asarray(s_star, dtype=float).reshape(3)
    R_hat = float(R_hat)
    if not np.isfinite(R_hat) or R_hat <= 0:
        raise ValueError(f'radius estimate must be finite and > 0, got {R_hat}')
    ns2 = float(s @ s)
    if not np.isfinite(ns2) or ns2 <= 0 or not np.isfinite(e).all():
        raise ValueError('s must be finite and non-zero')
    r2 = 1.0 / ns2
    k = r2 / (r2 + R_hat ** 2)
    v = lam * R_hat * k * (R_hat ** 2 * s * float(s @ e) + e)
    w = lam * R_hat ** 2 * k * cross(s, e)
    return np.concatenate([v, w])


def marked_sphere_interaction(s_n1: np.ndarray, tu: np.ndarray, R_hat: float) -> np.ndarray:
    """Thesis 3.14: ``[[−I₃/R̂, [s_n1]×], [0, L_ω(θu)]]`` for ``s_n = (cO/R, θu(c*R_c))``."""
    R_hat = float(R_hat)
    if not np.isfinite(R_hat) or R_hat <= 0:
        raise ValueError(f'radius estimate must be finite and > 0, got {R_hat}')
    L = np.zeros((6, 6))
    L[:3, :3] = -np.eye(3) / R_hat
    L[:3, 3:] = skew(np.asarray(s_n1, dtype=float).reshape(3))
    L[3:, 3:] = L_omega(np.asarray(tu, dtype=float).reshape(3))
    return L


def marked_sphere_twist(s_n1: np.ndarray, s_n1_star: np.ndarray, tu: np.ndarray,
                        R_hat: float, lam: float) -> np.ndarray:
    """
    Thesis 3.14 with (1.16), solved by block substitution (θu* = 0).

    ``ω = −λ L_ω⁻¹ θu`` (= ``−λ θu``, since ``L_ω θu = θu``), then ``−v/R̂ = −λ e₁ − [s_n1]× ω``,
    i.e. ``v = λ R̂ (e₁ − [s_n1]× θu)`` with ``e₁ = s_n1 − s_n1*``.
    """
    s_n1 = np.asarray(s_n1, dtype=float).reshape(3)
    tu = np.asarray(tu, dtype=float).reshape(3)
    L = marked_sphere_interaction(s_n1, tu, R_hat)
    e = np.concatenate([s_n1 - np.asarray(s_n1_star, dtype=float).reshape(3), tu])
    return upper_triangular_twist(L, e, 3, lam)


def marked_sphere_3d_twist(s_t: np.ndarray, tu: np.ndarray, c_star_R_c: np.ndarray,
                           R_hat: float, lam: float) -> np.ndarray:
    """
    Thesis 3.17–3.18: ``s = (s_t, θu)``, ``L̂ = diag(c*R_c/R̂, L_ω)``.

    So ``v = −λ R̂ c*R_cᵀ s_t``.

    ``s_t = s_n1* − c*R_c s_n1`` (its desired value is 0), ``ω = −λ L_ω⁻¹ θu``.
    """
    lam = _check_gain(lam)
    R = np.asarray(c_star_R_c, dtype=float)
    if R.shape != (3, 3):
        raise ValueError(f'c*R_c must be 3x3, got {R.shape}')
    R_hat = float(R_hat)
    if not np.isfinite(R_hat) or R_hat <= 0:
        raise ValueError(f'radius estimate must be finite and > 0, got {R_hat}')
    tu = np.asarray(tu, dtype=float).reshape(3)
    v = -lam * R_hat * (R.T @ np.asarray(s_t, dtype=float).reshape(3))
    w = _solve(L_omega(tu), -lam * tu, 'L_omega')
    return np.concatenate([v, w])
