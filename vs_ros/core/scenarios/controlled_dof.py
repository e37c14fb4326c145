"""
The pose error a feature family can control, and the motions it leaves free.

A family whose desired interaction matrix ``L*`` (restricted to the
controlled twist components ``dof``) has rank < 6 cannot bring the camera to
the desired pose: the null space of ``L*`` holds camera motions that do not
change the features (a sphere's three rotations about its centre, thesis
§2.3; a circle's rotation about its axis, §2.5; a point pair's rotation about
its line, §2.1.3) and the components outside ``dof`` are never commanded
(a unicycle, §3.1).  Reporting the full pose error of such a run as "not
converged", or as "converged" with 400 mm of error, says nothing true.

The pose error is split instead: with ``ξ = log(c*Tc)`` the constant twist of
the desired camera frame that reaches the current pose (the camera moves as
``oTc = oTc* exp(ξ)``), the features change to first order by ``L* ξ``, so
``ξ_c = P ξ`` with ``P`` the orthogonal projector onto the row space of
``L*_dof`` is the part of the pose error the features see.  A motion in a
one-parameter subgroup of the null space (all three examples above) is a
constant twist that leaves ``s`` unchanged all along, so it projects to
exactly zero however large it is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.se3 import inv, log_se3

#: names of the twist components (thesis notation), index = component
TWIST_NAMES = ('vx', 'vy', 'vz', 'ωx', 'ωy', 'ωz')


@dataclass(frozen=True)
class ControlledDof:
    """What a family controls: a projector on ``(v, ω)`` twists and the free motions."""

    projector: np.ndarray          # 6×6 projector onto the controlled twists
    rank: int                      # number of controlled DOF
    free: tuple[str, ...]          # readable names of the free motions (empty: none)

    @property
    def full(self) -> bool:
        """Return True when every DOF is controlled."""
        return self.rank == 6

    def error(self, oTc: np.ndarray, oTc_star: np.ndarray) -> tuple[float, float]:
        """Return the translation (m) and rotation (rad) error in the controlled DOF."""
        xi = self.projector @ log_se3(inv(oTc_star) @ oTc)
        return float(np.linalg.norm(xi[:3])), float(np.linalg.norm(xi[3:]))

    def summary(self, oTc: np.ndarray, oTc_star: np.ndarray) -> str:
        """Pose error phrase: the full error, or the controlled one and the free motions."""
        from ..geometry.se3 import pose_error
        t, r = pose_error(oTc, oTc_star)
        if self.full:
            return f'final pose error: {t * 1e3:.3f} mm, {np.rad2deg(r):.4f} deg'
        tc, rc = self.error(oTc, oTc_star)
        return (f'pose error in the controlled DOF: {tc * 1e3:.3f} mm, {np.rad2deg(rc):.4f} deg '
                f'({self.describe()}; full pose error {t * 1e3:.1f} mm, {np.rad2deg(r):.2f} deg '
                'not controlled)')

    def describe(self) -> str:
        """One phrase: ``"6 of 6 DOF"`` or ``"5 of 6 DOF, free: …"``."""
        if self.full:
            return '6 of 6 DOF'
        return (f'{self.rank} of 6 DOF, free (in the desired camera frame): '
                f'{"; ".join(self.free)}')


def controlled_dof(L_star: np.ndarray, dof=range(6), rel_tol: float = 1e-6) -> ControlledDof:
    """
    Split the camera twists into the ones the features see and the free ones.

    The projector is onto the row space of the whole ``L*``; ``rank`` counts
    what the controller can command (``rank L*_dof``).  The free motions are
    the null space of ``L*`` (named as rotations/translations where they are)
    and the twist components outside ``dof``.
    """
    L = np.asarray(L_star, dtype=float).reshape(-1, 6)
    dof = sorted({int(i) for i in dof})
    _, sv, Vt = np.linalg.svd(L)
    tol = rel_tol * max(sv.max(initial=0.0), 1e-300)
    r = int(np.sum(sv > tol))
    rows = Vt[:r]                                  # orthonormal basis of the row space
    P = rows.T @ rows
    sd = np.linalg.svd(L[:, dof], compute_uv=False)
    r_cmd = int(np.sum(sd > tol))
    free = []
    if r < 6:
        free.append(_describe_null(Vt[r:]))
    outside = [TWIST_NAMES[i] for i in range(6) if i not in dof]
    if outside:
        free.append(f'{", ".join(outside)} not commanded (dof)')
    return ControlledDof(P, r_cmd, tuple(free))


def _fmt(x) -> str:
    # rounded first: a zero of the null space at −1e-17 prints 0.000, not −0.000, on every CPU
    return '(' + ', '.join(f'{v:.3f}' for v in np.round(np.asarray(x, float), 3) + 0.0) + ')'


def _describe_null(N: np.ndarray) -> str:
    """Readable description of the null-space twists ``N`` (rows ``(v, ω)``)."""
    m = len(N)
    W, V = N[:, 3:], N[:, :3]
    if np.linalg.norm(W) < 1e-9:
        if m == 1:
            return f'the translation along {_fmt(V[0] / np.linalg.norm(V[0]))}'
        return f'{m} translations'
    # rotations about one point q (v = q × ω for every null twist)?  least squares for q
    A = np.vstack([-_skew(w) for w in W])          # q × ω = −[ω]× q
    q, *_ = np.linalg.lstsq(A, V.reshape(-1), rcond=None)
    if np.linalg.norm(A @ q - V.reshape(-1)) < 1e-6 * max(np.linalg.norm(V), 1.0):
        if m == 1:
            u = W[0] / np.linalg.norm(W[0])
            q = q - u * (u @ q)                    # the axis point nearest the camera
            return f'the rotation about the axis through {_fmt(q)} m along {_fmt(u)}'
        return f'the {m} rotations about the point {_fmt(q)} m'
    if m == 2:
        return '; '.join(_describe_null(n[None]) for n in N)
    if m > 2:
        return f'{m} motions that leave the features unchanged (null space of L*)'
    return f'the screw motion {_fmt(N[0])} (v, ω) of the null space of L*'


def _skew(w) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
