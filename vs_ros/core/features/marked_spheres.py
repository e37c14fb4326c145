"""
Marked-sphere features and pose from one image (thesis §3.4, App. G; digest §4.4).

Two objects: the *CC sphere* (Cowan 05: a sphere with a surface point P1 and a
point P3 on the tangent at P1, ``OP1 ⊥ P1P3``) and the *special sphere* (two
surface marks P1, P2).  From the sphere's ``s_n1 = O/R`` and the marks' unit
vectors ``p_is`` one recovers ``cR_o`` and ``cO/R`` (3.13, 3.16, G.1–G.11).

Object frame convention (the one the reconstruction returns): origin at O,
``r3 = (O − P1)/R`` (so ``oP1 = (0, 0, −R)``), ``r2`` along the component
orthogonal to r3 of ``P3 − P1`` (CC) or of ``P1 − P2`` (special; thesis
3.16/G.10 — G.9 prints ``P2 − P1``), ``r1 = r2 × r3``.

Families:

* :class:`MarkedSphereCowan` — ``s_cc = (r, o_s, ζ)``, ``ζ = θu(V V*ᵀ)`` (3.10–3.11);
* :class:`MarkedSphereSn` — ``s_n = (O/R, θu(c*R_c))``, ``L = [[−I3/R, [s_n1]×], [0, L_ω]]``
  (3.12–3.15);
* :class:`MarkedSphereTranslation` — ``s = (c*t_c/R, θu)``, ``L = diag(c*R_c/R, L_ω)``
  (3.17–3.18).

Plus Theorem 3.5's eigenvalues and monotonic-decrease bounds (G.12–G.14).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Feature, FeatureError, SingularConfiguration
from .spheres import _as_centre, _check_radius, ALL_CAMERAS
from ..geometry.se3 import exp_so3, L_omega, L_omega_minus, log_so3, skew
from ..geometry.vectors import cross

CC, SPECIAL = 'cc', 'special'
#: unit-vector separation below which two marks are treated as coincident
MIN_MARK_SEPARATION = 1e-9
#: r² − sin²φ below −this: the mark's ray misses the sphere (not a visible mark)
RAY_TOLERANCE = 1e-9


def _check_kind(kind: str) -> str:
    if kind not in (CC, SPECIAL):
        raise FeatureError(f"marked-sphere kind must be 'cc' or 'special', got {kind!r}")
    return kind


def _unit(v, what: str) -> np.ndarray:
    v = np.asarray(v, dtype=float).reshape(-1)
    if v.shape != (3,) or not np.isfinite(v).all():
        raise FeatureError(f'{what} must be a finite 3-vector, got {v!r}')
    n = np.linalg.norm(v)
    if abs(n - 1.0) > 1e-6:
        raise FeatureError(f'{what} must be a unit vector (‖·‖ = {n})')
    return v / n


def _normalise(v: np.ndarray, what: str) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if n < MIN_MARK_SEPARATION:
        raise SingularConfiguration(f'{what} vanishes: the marks coincide in the image')
    return v / n


# --------------------------------------------------------------------------- geometry
@dataclass(frozen=True)
class MarkedSphere:
    """
    A marked sphere in its own frame (origin at O): radius and two marks ``(2, 3)``.

    ``marks[0]`` is P1 (on the surface); ``marks[1]`` is P3 on the tangent at
    P1 (CC) or P2 on the surface (special).
    """

    radius: float
    marks: np.ndarray
    kind: str

    def __post_init__(self):
        _check_kind(self.kind)
        R = _check_radius(self.radius)
        M = np.asarray(self.marks, dtype=float)
        if M.shape != (2, 3) or not np.isfinite(M).all():
            raise FeatureError(f'marks must be a finite (2, 3) array, got {M!r}')
        if abs(np.linalg.norm(M[0]) - R) > 1e-9 * R:
            raise FeatureError('P1 must lie on the sphere')
        if self.kind == SPECIAL and abs(np.linalg.norm(M[1]) - R) > 1e-9 * R:
            raise FeatureError('P2 of a special sphere must lie on the sphere')
        if self.kind == CC and abs(M[0] @ (M[1] - M[0])) > 1e-9 * R * R:
            raise FeatureError('P3 of a CC sphere must lie on the tangent at P1 (OP1 ⊥ P1P3)')
        object.__setattr__(self, 'radius', R)
        object.__setattr__(self, 'marks', M)

    @classmethod
    def cc(cls, radius: float, tangent_length: float) -> 'MarkedSphere':
        """CC sphere in the canonical frame: ``P1 = (0, 0, −R)``, ``P3 = P1 + (0, d, 0)``."""
        return cls(radius, np.array([[0.0, 0.0, -radius],
                                     [0.0, float(tangent_length), -radius]]), CC)

    @classmethod
    def special(cls, radius: float, angle: float) -> 'MarkedSphere':
        """
        Build the special sphere.

        ``P1 = (0, 0, −R)``, ``P2 = R(0, −sin β, −cos β)``, 0 < β < π.
        """
        return cls(radius, radius * np.array([[0.0, 0.0, -1.0],
                                              [0.0, -np.sin(angle), -np.cos(angle)]]), SPECIAL)

    def view(self, cTo: np.ndarray) -> 'MarkedSphereView':
        """Return the object seen from a camera with pose ``cTo`` (camera-frame O, P1, P2)."""
        cTo = np.asarray(cTo, dtype=float)
        Rm, t = cTo[:3, :3], cTo[:3, 3]
        P = self.marks @ Rm.T + t
        return MarkedSphereView(t.copy(), self.radius, P[0], P[1], self.kind)


@dataclass(frozen=True)
class MarkedSphereView:
    """Camera-frame geometry: centre O, radius, mark P1 and the second mark, and the kind."""

    centre: np.ndarray
    radius: float
    p1: np.ndarray
    p2: np.ndarray
    kind: str

    def marks_visible(self) -> bool:
        """Return True when the camera is outside and both marks face it (P3 is not occluded)."""
        cO, R = self.centre, self.radius
        if np.linalg.norm(cO) <= R:
            return False
        ok1 = (self.p1 - cO) @ self.p1 < 0
        if self.kind == SPECIAL:
            return bool(ok1 and (self.p2 - cO) @ self.p2 < 0)
        return bool(ok1 and _ray_hits_behind(cO, R, self.p2))

    def image(self) -> 'MarkedSphereImage':
        """Return the noise-free measurements: ``s_n1 = O/R`` and the marks' unit vectors."""
        if not self.marks_visible():
            raise FeatureError('a mark is hidden or the camera is inside the sphere')
        return MarkedSphereImage(self.centre / self.radius,
                                 self.p1 / np.linalg.norm(self.p1),
                                 self.p2 / np.linalg.norm(self.p2), self.kind)


def _ray_hits_behind(cO, R, P) -> bool:
    """Return True unless the sphere occludes the point P (P is off the sphere)."""
    d = P / np.linalg.norm(P)
    b = d @ cO
    disc = b * b - (cO @ cO - R * R)
    if disc <= 0:
        return True
    return bool(b - np.sqrt(disc) >= np.linalg.norm(P) * (1 - 1e-12))


@dataclass(frozen=True)
class MarkedSphereImage:
    """Measurements: ``s_n1 = o_s/r`` (ellipse or spherical moments) and ``p1s``, ``p2s``."""

    s_n1: np.ndarray
    p1s: np.ndarray
    p2s: np.ndarray
    kind: str

    def __post_init__(self):
        _check_kind(self.kind)
        object.__setattr__(self, 's_n1', _as_centre(self.s_n1))
        object.__setattr__(self, 'p1s', _unit(self.p1s, 'p1s'))
        object.__setattr__(self, 'p2s', _unit(self.p2s, 'p2s'))
        if np.linalg.norm(self.p1s - self.p2s) < MIN_MARK_SEPARATION:
            raise SingularConfiguration('the two marks coincide in the image')


def marked_sphere_frame(view: MarkedSphereView) -> np.ndarray:
    """Ground-truth ``cR_o = [r1 r2 r3]`` of the convention above, from camera-frame points."""
    cO, R = view.centre, view.radius
    r3 = (cO - view.p1) / R
    r3 = r3 / np.linalg.norm(r3)
    a = view.p2 - view.p1 if view.kind == CC else view.p1 - view.p2
    r2 = _normalise(a - (a @ r3) * r3, 'the in-plane mark direction')
    return np.column_stack([cross(r2, r3), r2, r3])


# --------------------------------------------------------------------------- reconstruction
def surface_point_scale(s_n1, ps) -> np.ndarray:
    """
    ``k_i = ‖cP_i‖/R = (cos φ_i − √(r² − sin²φ_i))/r`` (thesis G.3–G.4, visible root σ = −1).

    ``cos φ_i = o_sᵀp_is`` (the text writes "φ_i = o_sᵀp_is"); ``ps`` is (N, 3).
    """
    s = _as_centre(s_n1)
    ps = np.atleast_2d(np.asarray(ps, dtype=float))
    r = 1.0 / np.linalg.norm(s)
    os_ = s * r
    c = ps @ os_
    disc = r * r - (1.0 - c * c)
    if np.any(disc < -RAY_TOLERANCE) or np.any(c <= 0):
        raise FeatureError('a mark direction misses the sphere: it is not a visible surface mark')
    return (c - np.sqrt(np.maximum(disc, 0.0))) / r


def marked_sphere_rotation(image: MarkedSphereImage) -> np.ndarray:
    """
    ``cR_o = [r1 r2 r3]`` from one image (thesis 3.13 for CC, 3.16 for special, G.5–G.11).

    ``r3 = s_n1 − k1 p1s``; CC: ``r2 = normalise(v2 − (r3ᵀv2/r3ᵀv1) v1)`` with
    ``v1 = p1s``, ``v2 = normalise(Γ_v1 (p3s − p1s))`` (3.10); special:
    ``a = k1 p1s − k2 p2s = (P1 − P2)/R``, ``r2 = normalise(a − (aᵀr3) r3)``;
    ``r1 = r2 × r3``.
    """
    s, p1, p2 = image.s_n1, image.p1s, image.p2s
    k1 = surface_point_scale(s, p1)[0]
    r3 = s - k1 * p1
    r3 = r3 / np.linalg.norm(r3)
    if image.kind == CC:
        v1 = p1
        v2 = _normalise(p2 - p1 - ((p2 - p1) @ v1) * v1, 'v2 = Γ_v1(p3s − p1s)')
        den = r3 @ v1
        if den < MIN_MARK_SEPARATION:
            raise SingularConfiguration('r3ᵀv1 = 0: P1 is on the rim (grazing view)')
        r2 = _normalise(v2 - (r3 @ v2) / den * v1, 'r2')
    else:
        k2 = surface_point_scale(s, p2)[0]
        a = k1 * p1 - k2 * p2
        r2 = _normalise(a - (a @ r3) * r3, 'a12 − (a12ᵀr3) r3')
    return np.column_stack([cross(r2, r3), r2, r3])


def marked_sphere_pose(image: MarkedSphereImage) -> tuple[np.ndarray, np.ndarray]:
    """Partial pose ``(cR_o, ct_o/R)`` from one image; ``ct_o/R = s_n1`` (thesis 3.12, §3.4.2)."""
    return marked_sphere_rotation(image), image.s_n1.copy()


def cowan_frame(image: MarkedSphereImage) -> np.ndarray:
    """``V = [v1 v2 v3]`` of Cowan's feature (3.10): ``v1 = p1s``, ``v2 ∝ Γ_v1(p3s − p1s)``."""
    v1 = image.p1s
    v2 = _normalise(image.p2s - v1 - ((image.p2s - v1) @ v1) * v1, 'v2')
    return np.column_stack([v1, v2, cross(v1, v2)])


# --------------------------------------------------------------------------- families
def _as_image(obs) -> MarkedSphereImage:
    if isinstance(obs, MarkedSphereImage):
        return obs
    if isinstance(obs, MarkedSphereView):
        return obs.image()
    raise FeatureError('expected a MarkedSphereImage (measurements) or a MarkedSphereView')


def _check_rotation(Rm, what: str) -> np.ndarray:
    Rm = np.asarray(Rm, dtype=float)
    if Rm.shape != (3, 3) or not np.isfinite(Rm).all() or \
            np.abs(Rm.T @ Rm - np.eye(3)).max() > 1e-6 or np.linalg.det(Rm) < 0:
        raise FeatureError(f'{what} must be a rotation matrix')
    return Rm


def _as_vector(s, n: int, what: str) -> np.ndarray:
    s = np.asarray(s, dtype=float).reshape(-1)
    if s.shape != (n,) or not np.isfinite(s).all():
        raise FeatureError(f'{what} has {n} finite components, got {s!r}')
    return s


class MarkedSphereCowan(Feature):
    """
    Cowan's ``s_cc = (r, o_s, ζ)``, ``ζ = θu(V V*ᵀ)`` (thesis 3.10–3.11), CC sphere.

    ``V_star`` is V at the desired pose (:func:`cowan_frame` of the desired image).
    """

    name = 'marked_sphere_cowan'
    cameras = ALL_CAMERAS

    def __init__(self, V_star: np.ndarray):
        self.V_star = _check_rotation(V_star, 'V*')

    @classmethod
    def from_desired(cls, desired) -> 'MarkedSphereCowan':
        """Build from the desired image (or view) of a CC sphere."""
        return cls(cowan_frame(_as_image(desired)))

    def labels(self) -> tuple[str, ...]:
        return ('r', 'osx', 'osy', 'osz', 'zeta_x', 'zeta_y', 'zeta_z')

    def from_image(self, obs) -> np.ndarray:
        """``s_cc`` from measurements (``r = 1/‖s_n1‖``, ``o_s = r s_n1``)."""
        img = _as_image(obs)
        r = 1.0 / np.linalg.norm(img.s_n1)
        zeta = log_so3(cowan_frame(img) @ self.V_star.T)
        return np.concatenate([[r], r * img.s_n1, zeta])

    def from_geometry(self, view: MarkedSphereView) -> np.ndarray:
        """``s_cc`` from the camera-frame geometry (noise-free image)."""
        return self.from_image(view)

    def interaction_matrix(self, s, R_hat) -> np.ndarray:
        """
        Thesis 3.11, with the ζ rows left-multiplied by ``L_ω⁻(ζ)`` (exact; digest §8.1).

        ``[(r²/R)o_sᵀ, 0]``, ``[−(r/R)Γ_os, [o_s]×]``,
        ``L_ω⁻(ζ)[−(α v1v3ᵀ − v2v3ᵀ + v3v2ᵀ)/(Rβ), −I3]``, with
        ``α = o_sᵀv2/√(r² − sin²φ)``, ``β = (cos φ − √(r² − sin²φ))/r``,
        ``cos φ = o_sᵀv1`` and ``V = exp([ζ]×) V*``.  (3.11 as printed is exact
        only at ζ = 0.)
        """
        s = _as_vector(s, 7, 's_cc')
        R = _check_radius(R_hat)
        r, os_, zeta = s[0], s[1:4], s[4:]
        V = exp_so3(zeta) @ self.V_star
        v1, v2, v3 = V[:, 0], V[:, 1], V[:, 2]
        c = os_ @ v1
        disc = r * r - (1.0 - c * c)
        if disc <= 0:
            raise SingularConfiguration('P1 is on the rim of the dome (r² = sin²φ)')
        q = np.sqrt(disc)
        alpha = (os_ @ v2) / q
        beta = (c - q) / r
        Lw = L_omega_minus(zeta)
        L = np.zeros((7, 6))
        L[0, :3] = r * r / R * os_
        L[1:4, :3] = -(r / R) * (np.eye(3) - np.outer(os_, os_))
        L[1:4, 3:] = skew(os_)
        Lzv = -(alpha * np.outer(v1, v3) - np.outer(v2, v3) + np.outer(v3, v2)) / (R * beta)
        L[4:, :3] = Lw @ Lzv
        L[4:, 3:] = -Lw
        return L


class MarkedSphereSn(Feature):
    """``s_n = (O/R, θu(c*R_c))``, ``c*R_c = c*R_o cR_oᵀ`` (thesis 3.12–3.16), CC or special."""

    name = 'marked_sphere_sn'
    cameras = ALL_CAMERAS

    def __init__(self, R_star: np.ndarray):
        #: ``c*R_o``: the object's orientation at the desired pose
        self.R_star = _check_rotation(R_star, 'c*R_o')

    @classmethod
    def from_desired(cls, desired) -> 'MarkedSphereSn':
        """Build from the desired image (or view): ``c*R_o`` by (3.13)/(3.16)."""
        return cls(marked_sphere_rotation(_as_image(desired)))

    def labels(self) -> tuple[str, ...]:
        return ('Ox/R', 'Oy/R', 'Oz/R', 'tux', 'tuy', 'tuz')

    def from_image(self, obs) -> np.ndarray:
        """``s_n`` from measurements (pose from one image, then θu)."""
        img = _as_image(obs)
        cRo = marked_sphere_rotation(img)
        return np.concatenate([img.s_n1, log_so3(self.R_star @ cRo.T)])

    def from_geometry(self, view: MarkedSphereView) -> np.ndarray:
        """``s_n`` from the camera-frame geometry."""
        return self.from_image(view)

    def interaction_matrix(self, s, R_hat) -> np.ndarray:
        """Thesis 3.14–3.15: ``[[−I3/R̂, [s_n1]×], [0, L_ω(θu)]]``."""
        s = _as_vector(s, 6, 's_n')
        R = _check_radius(R_hat)
        L = np.zeros((6, 6))
        L[:3, :3] = -np.eye(3) / R
        L[:3, 3:] = skew(s[:3])
        L[3:, 3:] = L_omega(s[3:])
        return L


class MarkedSphereTranslation(Feature):
    """``s = (s_n1* − c*R_c s_n1, θu) = (c*t_c/R, θu)`` (thesis 3.17–3.18): straight 3D path."""

    name = 'marked_sphere_translation'
    cameras = ALL_CAMERAS

    def __init__(self, s_n1_star: np.ndarray, R_star: np.ndarray):
        self.s_n1_star = _as_centre(s_n1_star)
        self.R_star = _check_rotation(R_star, 'c*R_o')

    @classmethod
    def from_desired(cls, desired) -> 'MarkedSphereTranslation':
        """Build from the desired image (or view)."""
        img = _as_image(desired)
        return cls(img.s_n1, marked_sphere_rotation(img))

    def labels(self) -> tuple[str, ...]:
        return ('tx/R', 'ty/R', 'tz/R', 'tux', 'tuy', 'tuz')

    def from_image(self, obs) -> np.ndarray:
        """``(c*t_c/R, θu)`` from measurements."""
        img = _as_image(obs)
        Rc = self.R_star @ marked_sphere_rotation(img).T
        return np.concatenate([self.s_n1_star - Rc @ img.s_n1, log_so3(Rc)])

    def from_geometry(self, view: MarkedSphereView) -> np.ndarray:
        """From the camera-frame geometry."""
        return self.from_image(view)

    def interaction_matrix(self, s, R_hat) -> np.ndarray:
        """Thesis 3.18: ``diag(c*R_c/R̂, L_ω)`` with ``c*R_c = exp([θu]×)``."""
        s = _as_vector(s, 6, 's')
        R = _check_radius(R_hat)
        L = np.zeros((6, 6))
        L[:3, :3] = exp_so3(s[3:]) / R
        L[3:, 3:] = L_omega(s[3:])
        return L


# --------------------------------------------------------------------------- Theorem 3.5
def theorem_3_5_matrix(s_n1_star, R: float, R_hat: float) -> np.ndarray:
    """``L_sn* L̂_sn*⁻¹`` at the equilibrium (θu = 0), thesis G.14."""
    f = MarkedSphereSn(np.eye(3))
    s = np.concatenate([_as_centre(s_n1_star), np.zeros(3)])
    return f.interaction_matrix(s, R) @ np.linalg.inv(f.interaction_matrix(s, R_hat))


def theorem_3_5_eigenvalues(r_star: float, R: float, R_hat: float):
    """
    Eigenvalues (ascending) of ``L L̂⁻¹`` and of its symmetric part at s* (thesis G.14, G.2).

    ``L L̂⁻¹``: R̂/R (×3) and 1 (×3).  Symmetric part: 1, R̂/R,
    ``(R̂ + R ± |R̂ − R| a)/(2R)`` (each ×2), ``a = √(1 + 1/r*²)``.
    """
    R, R_hat = _check_radius(R), _check_radius(R_hat)
    if not 0 < r_star < 1:
        raise FeatureError(f'r* = R/‖O*‖ must be in (0, 1), got {r_star}')
    k = R_hat / R
    a = np.sqrt(1.0 + 1.0 / r_star ** 2)
    g3 = (R_hat + R + abs(R_hat - R) * a) / (2 * R)
    g4 = (R_hat + R - abs(R_hat - R) * a) / (2 * R)
    return (np.sort([k, k, k, 1.0, 1.0, 1.0]), np.sort([1.0, k, g3, g3, g4, g4]))


def theorem_3_5_bounds(r_star: float) -> tuple[float, float]:
    """``((a−1)/(a+1), (a+1)/(a−1))``: R̂/R range for a monotonic error decrease (Theorem 3.5)."""
    if not 0 < r_star < 1:
        raise FeatureError(f'r* = R/‖O*‖ must be in (0, 1), got {r_star}')
    a = np.sqrt(1.0 + 1.0 / r_star ** 2)
    return (a - 1.0) / (a + 1.0), (a + 1.0) / (a - 1.0)
