"""
Classical visual-servoing control laws (thesis §1.2).

``v_c = −λ L̂⁺ e`` (thesis 1.15/1.16) with ``L̂`` the current matrix, the
desired one ``L̂_{s*}`` (1.26), the mean ``(L̂ + L̂*)/2`` (1.27) or the blend
``k L̂ + (1 − k) L̂*`` (1.28).  The pseudo-inverse uses a relative
singular-value threshold and reports the condition number.

Cost (docs/PERFORMANCE.md): the matrices are tiny (``8 × 6`` for four
points), so the time goes into call overheads, not flops.  The SVDs are
therefore single direct LAPACK calls: ``dgesdd`` for :func:`damped_pinv`
and ``dgelss`` for :func:`pinv_solve`, which applies the truncated
pseudo-inverse to one error vector without forming it and returns the
singular values as well — the same threshold rule, the exact 2-norm
condition number, one call.  The normal equations ``LᵀL`` (Cholesky) were
measured too: with a condition number that is honest (the eigenvalues of
``LᵀL``) they cost more than ``dgelss`` and lose half the digits.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
import math

import numpy as np
from scipy.linalg import lapack as _lapack

_gesdd = _lapack.dgesdd
_gelss = _lapack.dgelss
_posv = _lapack.dposv
_multiply = np.multiply
_matmul = np.matmul
_sqrt = math.sqrt

#: the normal-equations fast path (:func:`normal_solve`) is used only below this
#: Frobenius condition number: its relative error is then below about
#: ``κ² ε ≈ 1e6 · 1.1e-16 ≈ 1e-10`` (the SVD's is ``κ ε``)
FAST_MAX_COND = 1e3


class InteractionChoice(str, Enum):
    """Which interaction matrix the law inverts (thesis 1.15, 1.26–1.28)."""

    CURRENT = 'current'
    DESIRED = 'desired'
    MEAN = 'mean'
    BLEND = 'blend'


@dataclass(frozen=True)
class PinvResult:
    """A pseudo-inverse with its diagnostics."""

    pinv: np.ndarray
    rank: int
    cond: float
    singular_values: np.ndarray


def damped_pinv(L: np.ndarray, rel_threshold: float = 1e-6) -> PinvResult:
    """
    Moore–Penrose pseudo-inverse, singular values below ``rel_threshold·σ_max`` dropped.

    ``cond`` is ``σ_max/σ_min`` over *all* singular values (``inf`` when rank
    deficient), so a caller can see how close to singular ``L`` is.
    """
    L = np.asarray(L, dtype=float)
    if L.ndim != 2 or L.size == 0:
        raise ValueError(f'interaction matrix must be a non-empty 2-D array, got {L.shape}')
    if not np.isfinite(L).all():
        raise ValueError('interaction matrix contains NaN or inf')
    U, sv, Vt, info = _gesdd(L, compute_uv=1, full_matrices=0)
    if info != 0:
        raise np.linalg.LinAlgError('SVD did not converge')
    smax = sv[0]
    keep = sv > rel_threshold * smax if smax > 0 else np.zeros_like(sv, dtype=bool)
    inv_sv = np.where(keep, 1.0 / np.where(keep, sv, 1.0), 0.0)
    pinv = (Vt.T * inv_sv) @ U.T
    smin = sv[-1]
    cond = float(smax / smin) if smin > 0 else float('inf')
    return PinvResult(pinv, int(keep.sum()), cond, sv)


def pinv_solve(L: np.ndarray, e: np.ndarray, rel_threshold: float = 1e-6,
               norm: str = '2') -> tuple[np.ndarray, int, float]:
    """
    ``(L⁺ e, rank, cond)`` with the truncation rule of :func:`damped_pinv`, in one SVD.

    One LAPACK ``dgelss`` call: singular values ``≤ rel_threshold·σ_max`` are
    treated as zero (exactly the rule of :func:`damped_pinv`), ``rank`` counts
    the others and ``cond = σ_max/σ_min`` over all of them (``inf`` when
    ``σ_min = 0``).  The hot path of the servo step: ``L`` (``k × n``) and
    ``e`` (``k``) must be finite float arrays (the caller validates them).
    ``L⁺ e`` is a new array.  ``norm='fro'`` reports the Frobenius condition
    number instead (:func:`cond_from_singular_values`).
    """
    k, n = L.shape
    if k >= n:
        b = e
    else:                       # dgelss wants room for the n unknowns in b
        b = np.zeros(n)
        b[:k] = e
    _, x, sv, rank, _, info = _gelss(L, b, rel_threshold)
    if info != 0:
        raise np.linalg.LinAlgError('SVD did not converge')
    if norm != '2':
        return x[:n], int(rank), cond_from_singular_values(sv, norm)
    smin = float(sv[-1])
    cond = float(sv[0]) / smin if smin > 0 else math.inf
    return x[:n], int(rank), cond


def cond_from_singular_values(sv: np.ndarray, norm: str = '2') -> float:
    """
    Condition number of a matrix from all its singular values (``inf`` if one is 0).

    ``norm='2'``: ``κ₂ = σ_max/σ_min``.  ``norm='fro'``: the Frobenius-norm
    condition number ``κ_F = ‖L‖_F ‖L⁺‖_F = √(Σσᵢ² · Σσᵢ⁻²)``; for ``n``
    singular values ``κ₂ ≤ κ_F ≤ (n/2)(κ₂ + 1/κ₂)``.
    """
    smin = float(sv[-1])
    if not smin > 0:
        return math.inf
    if norm == '2':
        return float(sv[0]) / smin
    r = sv / sv[0]                      # scaled: no overflow for any finite σ
    ir = np.reciprocal(r)
    return _sqrt(float(r @ r) * float(ir @ ir))


def normal_solve(G: np.ndarray, rhs: np.ndarray, rel_threshold: float = 1e-6,
                 max_cond: float = FAST_MAX_COND, trace_A: float | None = None,
                 scale: float = 1.0):
    """
    ``(L⁺ e, κ_F(L))`` by Cholesky of ``LᵀL``, or ``None`` when the SVD must decide.

    The fast path of the servo step (``k ≥ n``, full column rank).  ``G`` is the
    Gram matrix ``[e L]ᵀ[e L]`` (``(n+1) × (n+1)``, one matrix product gives
    ``eᵀe``, ``Lᵀe`` and ``LᵀL``); ``rhs`` is a C-ordered ``(n+1) × n`` work
    array whose rows ``1…n`` hold the identity (row 0 is overwritten).  One
    LAPACK ``dposv`` call solves ``LᵀL [x | X] = [Lᵀe | I]``: ``x = L⁺e`` and
    ``X = (LᵀL)⁻¹``, whose trace is ``‖L⁺‖_F²``, so the **Frobenius condition
    number** ``κ_F = √(tr(LᵀL) · tr((LᵀL)⁻¹))`` comes exactly, at no extra
    call.  Since ``κ₂ ≤ κ_F``, ``κ_F < 1/rel_threshold`` proves that the SVD
    rule of :func:`pinv_solve` would keep every singular value, i.e. that both
    give the same ``L⁺e``; the result is returned only then and when
    ``κ_F ≤ max_cond`` (accuracy, see :data:`FAST_MAX_COND`), else ``None``
    (also when ``LᵀL`` is not numerically positive definite).  ``x`` is a new
    array.  ``trace_A``: ``tr(LᵀL)`` if the caller has it already.  ``scale``:
    return ``scale · L⁺e`` (e.g. ``−λ``; the scaling rides on the right-hand side).
    """
    return _normal_solve(G[1:, 1:], G[0, 1:], rhs[0], rhs.T, rel_threshold, max_cond,
                         sum(G.diagonal().tolist()[1:]) if trace_A is None else trace_A, scale)


def _normal_solve(A, Ate, rhs0, rhsT, rel_threshold, max_cond, trace_A, scale):
    """:func:`normal_solve` on views: ``A = LᵀL``, ``Ate = Lᵀe``, ``rhs0`` row 0, ``rhsT``."""
    if scale == 1.0:
        rhs0[:] = Ate
    else:
        _multiply(Ate, scale, out=rhs0)
    _, X, info = _posv(A, rhsT)
    if info != 0:
        return None
    kf = trace_A * sum(X.diagonal(1).tolist())      # X[i, i+1] = ((LᵀL)⁻¹)ᵢᵢ
    if not 0.0 < kf <= max_cond * max_cond or kf * rel_threshold * rel_threshold >= 1.0:
        return None
    return X[:, 0], _sqrt(kf)


def row_space_solve(L: np.ndarray, e: np.ndarray, rel_threshold: float = 1e-6,
                    max_cond: float = FAST_MAX_COND):
    """
    ``(L⁺ e, κ_F(L))`` for fewer features than unknowns (``k < n``), or ``None``.

    :func:`normal_solve`'s twin on the row space: for ``L`` (``k × n``) of full row
    rank, ``L⁺ = Lᵀ(LLᵀ)⁻¹``; one ``dposv`` call solves ``LLᵀ [y | Y] = [e | I]``,
    ``L⁺e = Lᵀy`` and ``tr(Y) = ‖L⁺‖_F²`` gives ``κ_F = √(tr(LLᵀ) tr((LLᵀ)⁻¹))``
    exactly.  The same acceptance rule (``κ_F ≤ max_cond`` and
    ``κ_F < 1/rel_threshold``, so that :func:`pinv_solve`'s truncation would keep
    every singular value and both give the same ``L⁺e``); ``None`` otherwise,
    also when ``LLᵀ`` is not numerically positive definite.  ``x`` is a new array.
    """
    k = L.shape[0]
    A = _matmul(L, L.T)
    rhs = np.empty((k + 1, k))             # C-ordered; its transpose is dposv's [e | I]
    rhs[0] = e
    rhs[1:] = _eye(k)
    trace_A = sum(A.diagonal().tolist())
    _, X, info = _posv(A, rhs.T)
    if info != 0:
        return None
    kf = trace_A * sum(X.diagonal(1).tolist())      # X[i, i+1] = ((LLᵀ)⁻¹)ᵢᵢ
    if not 0.0 < kf <= max_cond * max_cond or kf * rel_threshold * rel_threshold >= 1.0:
        return None
    return _matmul(L.T, X[:, 0]), _sqrt(kf)


_EYES: dict = {}


def _eye(k: int) -> np.ndarray:
    eye = _EYES.get(k)
    if eye is None:
        eye = _EYES[k] = np.eye(k)
    return eye


class NormalEquations:
    """
    :func:`normal_solve` for one work array ``W = [e | L]`` (``k × (n+1)``), called repeatedly.

    Holds the Gram matrix, the right-hand side and their views once, so a
    step costs one matrix product (:meth:`gram`) and one ``dposv`` call
    (:meth:`solve`) and nothing else.  ``W`` is the caller's array (written
    in place between steps); not re-entrant.
    """

    def __init__(self, W: np.ndarray):
        """Bind the work array ``W`` (C-ordered ``k × (n+1)``)."""
        n = W.shape[1] - 1
        self.W, self._WT = W, W.T
        self.G = np.empty((n + 1, n + 1))
        self._rhs = np.vstack([np.zeros((1, n)), np.eye(n)])
        self._views = (self.G[1:, 1:], self.G[0, 1:], self._rhs[0], self._rhs.T)

    def gram(self) -> np.ndarray:
        """Return ``G = WᵀW`` (the object's buffer, overwritten by the next call)."""
        return _matmul(self._WT, self.W, out=self.G)

    def solve(self, rel_threshold: float = 1e-6, max_cond: float = FAST_MAX_COND,
              trace_A: float | None = None, scale: float = 1.0):
        """:func:`normal_solve` on the last :meth:`gram`."""
        if trace_A is None:
            trace_A = sum(self.G.diagonal().tolist()[1:])
        return _normal_solve(*self._views, rel_threshold, max_cond, trace_A, scale)


def select_interaction(choice: InteractionChoice | str, L: np.ndarray | None,
                       L_star: np.ndarray | None, blend_k: float = 0.5) -> np.ndarray:
    """``L̂`` for the chosen law: current, desired, mean (1.27) or blend (1.28)."""
    choice = InteractionChoice(choice)
    if choice is InteractionChoice.CURRENT:
        if L is None:
            raise ValueError('the current-L law needs the current interaction matrix')
        return L
    if L_star is None:
        raise ValueError(f'the {choice.value} law needs the desired interaction matrix')
    if choice is InteractionChoice.DESIRED:
        return L_star
    if L is None:
        raise ValueError(f'the {choice.value} law needs the current interaction matrix')
    if L.shape != L_star.shape:
        raise ValueError(f'L {L.shape} and L* {L_star.shape} differ in shape')
    if choice is InteractionChoice.MEAN:
        return 0.5 * (L + L_star)
    if not 0.0 < blend_k <= 1.0:
        raise ValueError(f'blend_k must be in (0, 1], got {blend_k}')
    return blend_k * L + (1.0 - blend_k) * L_star


def ibvs_twist(e: np.ndarray, L_hat: np.ndarray, lam: float,
               rel_threshold: float = 1e-6) -> tuple[np.ndarray, PinvResult]:
    """``v_c = −λ L̂⁺ e`` (thesis 1.16); returns the twist and the pseudo-inverse."""
    e = np.asarray(e, dtype=float)
    if e.ndim != 1 or e.shape[0] != np.shape(L_hat)[0]:
        raise ValueError(f'error of shape {e.shape} does not match L of shape {np.shape(L_hat)}')
    if not np.isfinite(e).all():
        raise ValueError('error vector contains NaN or inf')
    if not lam > 0:
        raise ValueError(f'gain must be > 0, got {lam}')
    p = damped_pinv(L_hat, rel_threshold)
    return -lam * (p.pinv @ e), p
