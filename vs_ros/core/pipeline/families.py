"""
Feature families as the pipeline uses them: value from measurements, L with estimates.

Each :class:`ControlFamily` wraps one feature class of :mod:`vs_ros.core.features`
for one target kind and knows (a) how to turn the extractor's
:class:`~vs_ros.core.pipeline.measurement.Measurement` into ``s`` through the
camera model (image points are lifted to the unit sphere, which makes the
spherical families camera-agnostic), (b) ``s`` from ground-truth geometry, and
(c) the 3D estimates its interaction matrix needs, from one of three sources:

* ``ground_truth`` — the simulator's camera pose;
* ``constant`` — the thesis's constant guesses: point depth ``|P̂z|`` =
  ``depth.constant`` (§3.1.2; a distance ``|P̂z|/|p_sz|`` along each measured
  ray for the spherical families), and sphere radius ``R̂`` = ``radius.estimate``;
* ``desired`` — the depths / distances at the desired pose (``L̂*``-style).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from .measurement import Measurement
from .targets import Target
from ..cameras.base import CameraModel
from ..features import points as fpoints
from ..features.base import Feature, FeatureError
from ..features.marked_spheres import (MarkedSphereCowan, MarkedSphereImage, MarkedSphereSn,
                                       MarkedSphereTranslation)
from ..features.point_cloud import PointCloudDecoupled
from ..features.point_pairs import (PointPairDistance, PointPairOrientation, PointPairSegment,
                                    PointPairSegmentNormalised)
from ..features.spheres import (EllipseMomentEstimates, limb_plane,
                                sphere_centre_from_ellipse_moments, SphereCentre,
                                SphereCylindrical, SphereEllipseMoments)

DEPTH_SOURCES = ('ground_truth', 'constant', 'desired')

POINT_FAMILIES = ('point_xy', 'point_cylindrical', 'point_sphere', 'point_spherical',
                  'point_spherical_cartesian', 'point_catadioptric', 'point_cloud',
                  'point_pair_segment', 'point_pair_normalised', 'point_pair_distance_orientation')
SPHERE_FAMILIES = ('sphere_centre', 'sphere_cylindrical', 'sphere_s1')
MARKED_FAMILIES = ('marked_sphere_sn', 'marked_sphere_cowan', 'marked_sphere_translation')
#: 3D-circle families (thesis §2.5; :mod:`.circle_families`)
CIRCLE_FAMILIES = ('circle_ellipse_moments', 'circle_spherical_moments',
                   'circle_spherical_moments_yz')
#: line families (thesis §2.2; :mod:`.line_families`)
LINE_FAMILIES = ('line_spherical', 'line_spherical_cartesian', 'line_rho_theta', 'line_k3k4')
#: planar-region (polygon) families (thesis §2.4; :mod:`.region_families`,
#: :mod:`.image_moment_families`)
POLYGON_FAMILIES = ('polygon_spherical_moments', 'polygon_image_moments')
FAMILIES = (POINT_FAMILIES + SPHERE_FAMILIES + MARKED_FAMILIES + CIRCLE_FAMILIES + LINE_FAMILIES
            + POLYGON_FAMILIES)
KIND_OF = {**dict.fromkeys(POINT_FAMILIES, 'points'), **dict.fromkeys(SPHERE_FAMILIES, 'sphere'),
           **dict.fromkeys(MARKED_FAMILIES, 'marked_sphere'),
           **dict.fromkeys(CIRCLE_FAMILIES, 'circle'), **dict.fromkeys(LINE_FAMILIES, 'lines'),
           **dict.fromkeys(POLYGON_FAMILIES, 'polygon')}
#: families that need a perspective camera (their value is tied to the image plane)
PERSPECTIVE_ONLY = ('point_xy', 'point_cylindrical', 'sphere_s1', 'point_pair_segment',
                    'point_pair_normalised', 'circle_ellipse_moments', 'line_rho_theta',
                    'polygon_image_moments')
#: image-plane families whose value comes from the perspective (x, y) of the points
_FROM_XY = ('point_cylindrical', 'point_pair_segment', 'point_pair_normalised')

SPHERE_LABELS = ('sphere.gu', 'sphere.gv', 'sphere.n20', 'sphere.n11', 'sphere.n02')


class ControlFamily(ABC):
    """One feature family bound to a target; see the module docstring."""

    def __init__(self, name: str, target: Target, depth_source: str = 'ground_truth',
                 depth_constant: float = 0.8, radius_estimate: float = 0.0):
        if KIND_OF.get(name) is None:
            raise ValueError(f'unknown feature family {name!r}; expected one of {FAMILIES}')
        if KIND_OF[name] != target.kind:
            raise ValueError(f'feature {name!r} needs a {KIND_OF[name]} target, '
                             f'the scenario has a {target.type} target')
        self.name = name
        self.target = target
        self.configure(depth_source, depth_constant, radius_estimate)
        self._desired_cTo: np.ndarray | None = None

    def configure(self, depth_source: str, depth_constant: float,
                  radius_estimate: float = 0.0, depth_scale: float = 1.0) -> None:
        """Change the estimates used in ``L`` (``depth_scale``: k of |P̂z| = k|P*z|)."""
        if not (np.isfinite(depth_scale) and depth_scale > 0):
            raise ValueError(f'depth scale must be > 0, got {depth_scale}')
        if depth_source not in DEPTH_SOURCES:
            raise ValueError(f'depth source must be one of {DEPTH_SOURCES}, got {depth_source!r}')
        if not (np.isfinite(depth_constant) and depth_constant > 0):
            raise ValueError(f'constant depth must be > 0, got {depth_constant}')
        if not (np.isfinite(radius_estimate) and radius_estimate >= 0):
            raise ValueError(f'radius estimate must be >= 0 (0 = true radius), got '
                             f'{radius_estimate}')
        self.depth_source = depth_source
        self.depth_constant = float(depth_constant)
        self.radius_estimate = float(radius_estimate)
        self.depth_scale = float(depth_scale)

    def check_camera(self, camera: CameraModel) -> None:
        """Raise FeatureError when the family cannot use this camera model."""
        if self.name in PERSPECTIVE_ONLY and camera.name != 'perspective':
            raise FeatureError(f'{self.name} needs a perspective camera, got {camera.name}; '
                               'use a spherical family (e.g. point_spherical)')

    @property
    @abstractmethod
    def feature(self) -> Feature:
        """Return the feature-library object."""

    def labels(self) -> tuple[str, ...]:
        """Component labels."""
        return self.feature.labels()

    @abstractmethod
    def set_desired(self, cTo_star: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fix the desired pose; return ``(s*, L*)``."""

    @abstractmethod
    def from_truth(self, cTo: np.ndarray) -> np.ndarray:
        """``s`` from ground-truth geometry (no image)."""

    @abstractmethod
    def compute(self, meas: Measurement, camera: CameraModel,
                cTo_true: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """``(s, L)`` from measurements; raises FeatureError when they are lost."""

    @abstractmethod
    def compute_truth(self, cTo: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(s, L)`` from ground-truth geometry (no image), with the configured estimates."""


# ------------------------------------------------------------------------------ points
class PointControlFamily(ControlFamily):
    """Point families: measured dots lifted to the sphere; depths, distances or points."""

    _CLASSES = {
        'point_xy': fpoints.PointsXY, 'point_cylindrical': fpoints.PointsCylindrical,
        'point_sphere': fpoints.PointsSphere, 'point_spherical': fpoints.PointsSpherical,
        'point_spherical_cartesian': fpoints.PointsSphericalCartesian,
    }

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, xi: float = 0.0,
                 cloud_pairs=((0, 1), (0, 2)), cloud_frame=(0, 1)):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        n = target.n_points
        if name == 'point_catadioptric':
            self._feature = fpoints.PointsCatadioptric(n, xi)
        elif name in ('point_pair_segment', 'point_pair_normalised'):
            self._feature = (PointPairSegment() if name == 'point_pair_segment'
                             else PointPairSegmentNormalised())
        elif name == 'point_pair_distance_orientation':
            self._feature = PairDistanceOrientation()
        elif name == 'point_cloud':
            self._feature = PointCloudDecoupled(n, distance_pairs=tuple(map(tuple, cloud_pairs)),
                                                frame_pair=tuple(cloud_frame))
        else:
            self._feature = self._CLASSES[name](n)
        # which estimate the matrix takes: depth Z, distance ‖P‖, or the points P
        self._estimate = ('Z' if name in ('point_xy',) + _FROM_XY
                          else 'P' if name in ('point_cloud', 'point_pair_distance_orientation')
                          else 'dist')
        self._P_star: np.ndarray | None = None

    @property
    def feature(self) -> Feature:
        """Return the feature-library object."""
        return self._feature

    def _value(self, P_or_ps: np.ndarray, on_sphere: bool) -> np.ndarray:
        f = self._feature
        if self.name == 'point_xy':
            p = P_or_ps
            if np.any(p[:, 2] <= 0):
                raise FeatureError('a point is behind the image plane')
            return (p[:, :2] / p[:, 2:3]).reshape(-1)
        if self.name in _FROM_XY:
            p = P_or_ps
            if np.any(p[:, 2] <= 0):
                raise FeatureError('a point is behind the image plane')
            return f.from_xy(p[:, :2] / p[:, 2:3])
        ps = P_or_ps if on_sphere else P_or_ps / np.linalg.norm(P_or_ps, axis=1, keepdims=True)
        return f.from_sphere(ps)

    def _estimates(self, ps: np.ndarray, P_true: np.ndarray | None):
        kind = self._estimate
        if self.depth_source == 'ground_truth':
            if P_true is None:
                raise FeatureError('ground-truth depth requested but no camera pose is known')
            P = P_true
        elif self.depth_source == 'desired':
            if self._P_star is None:
                raise FeatureError('desired depths are unknown before set_desired()')
            # thesis §3.2: |P̂zi| = k |P*zi| (k = depth.scale)
            k = self.depth_scale
            if kind == 'Z':
                return k * self._P_star[:, 2]
            P = fpoints.estimated_points(ps, k * np.linalg.norm(self._P_star, axis=1))
        else:
            if kind == 'Z':
                return np.full(self.target.n_points, self.depth_constant)
            P = fpoints.estimated_points(ps, fpoints.distance_from_depth_guess(
                ps, self.depth_constant))
        if kind == 'Z':
            if np.any(P[:, 2] <= 0):
                raise FeatureError('a target point is behind the camera')
            return P[:, 2]
        return np.linalg.norm(P, axis=1) if kind == 'dist' else P

    def set_desired(self, cTo_star):
        """Fix the desired pose; return ``(s*, L*)`` (true desired depths)."""
        P = self.target.camera_points(cTo_star)
        self._P_star = P
        if self.name in ('point_cloud', 'point_pair_distance_orientation'):
            s = self._feature.set_desired(P)
        else:
            s = self._value(P, on_sphere=False)
        est = P[:, 2] if self._estimate == 'Z' else (
            np.linalg.norm(P, axis=1) if self._estimate == 'dist' else P)
        return s, self._feature.interaction_matrix(s, est)

    def from_truth(self, cTo):
        """``s`` from the true points."""
        return self._value(self.target.camera_points(cTo), on_sphere=False)

    def compute_truth(self, cTo):
        """``(s, L)`` from ground-truth geometry."""
        P = self.target.camera_points(cTo)
        s = self._value(P, on_sphere=False)
        ps = P / np.linalg.norm(P, axis=1, keepdims=True)
        return s, self._feature.interaction_matrix(s, self._estimates(ps, P))

    def compute(self, meas, camera, cTo_true):
        """``(s, L)`` from tracked dots (pixels → sphere via the camera model)."""
        self.check_camera(camera)
        uv, valid = meas.points(self.target.n_points)
        if not valid.all():
            lost = ', '.join(str(i) for i in np.flatnonzero(~valid))
            raise FeatureError(f'point(s) {lost} lost')
        if self.name == 'point_xy':
            # the fast path of the node: s = (x, y) straight from the pixels (no lift to the
            # sphere and back; check_camera made it a perspective camera) and depths only
            s = camera.pixel_to_metric(uv).reshape(-1)
            P_true = None if cTo_true is None else self.target.camera_points(cTo_true)
            return s, self._feature.interaction_matrix(s, self._estimates(None, P_true))
        xi = camera.xi or 0.0
        if self.name == 'point_catadioptric' and abs(xi - self._feature.xi) > 1e-12:
            self._feature = fpoints.PointsCatadioptric(self.target.n_points, xi)
        ps = camera.lift(uv)
        s = self._value(ps, on_sphere=True)
        P_true = None if cTo_true is None else self.target.camera_points(cTo_true)
        return s, self._feature.interaction_matrix(s, self._estimates(ps, P_true))


class PairDistanceOrientation(Feature):
    """
    Two points as ``(d12, ζ)``: distance on the sphere (thesis 2.19) and orientation (2.20–2.22).

    Four components: d12 controls translation only (rotation invariant), ζ is
    tied to the rotation by −I3; together they fix 4 of the 6 DOF.
    """

    name = 'point_pair_distance_orientation'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def __init__(self):
        self._d = PointPairDistance()
        self._zeta = PointPairOrientation()

    def labels(self) -> tuple[str, ...]:
        """Return ``d12`` then the ζ components."""
        return self._d.labels() + self._zeta.labels()

    def set_desired(self, P_star: np.ndarray) -> np.ndarray:
        """Fix V* from the desired points; return s*."""
        self._zeta.set_desired(P_star)
        return self.from_geometry(P_star)

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """Return ``s`` from the two unit vectors (2, 3)."""
        return np.concatenate([self._d.from_sphere(ps), self._zeta.from_sphere(ps)])

    def from_geometry(self, P: np.ndarray) -> np.ndarray:
        """Return ``s`` from the two points in the camera frame."""
        return self.from_sphere(P / np.linalg.norm(P, axis=1, keepdims=True))

    def interaction_matrix(self, s: np.ndarray, P_hat: np.ndarray) -> np.ndarray:
        """Stack (2.19) and the exact ζ matrix ``L_ω⁻(ζ)[L_ωv, −I3]``."""
        s = np.asarray(s, dtype=float)
        return np.vstack([self._d.interaction_matrix(s[:1], P_hat),
                          self._zeta.interaction_matrix(s[1:], P_hat)])


# ------------------------------------------------------------------------------ spheres
def sphere_centre_from_measurement(meas: Measurement, camera: CameraModel) -> np.ndarray:
    """``s_n1 = O/R`` from the measured ellipse moments (thesis 2.56–2.58, any ξ ≤ 1)."""
    vals = dict(zip(meas.labels, meas.values))
    try:
        px = [vals[k] for k in SPHERE_LABELS]
    except KeyError:
        raise FeatureError('the measurement has no sphere moments') from None
    if not np.isfinite(px).all():
        raise FeatureError('the sphere is lost')
    if camera.name == 'fisheye':
        raise FeatureError('sphere features through a fish-eye need spherical moments '
                           '(not produced by the ellipse extractor)')
    mu = np.array(camera.moments_to_metric(*px))
    return sphere_centre_from_ellipse_moments(mu, camera.xi or 0.0), mu


class SphereControlFamily(ControlFamily):
    """Sphere families (thesis §2.3): s_n1 = O/R, s_n2 = (ρ, θ, o_sz/r), classical s1."""

    _CLASSES = {'sphere_centre': SphereCentre, 'sphere_cylindrical': SphereCylindrical,
                'sphere_s1': SphereEllipseMoments}

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, **_):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        self._feature = self._CLASSES[name]()

    @property
    def feature(self) -> Feature:
        """Return the feature-library object."""
        return self._feature

    @property
    def R_hat(self) -> float:
        """Return the radius used in ``L`` (``radius.estimate``, 0 = the true radius)."""
        return self.radius_estimate or self.target.radius

    def _value_from_centre(self, s_n1, mu=None):
        if self.name == 'sphere_centre':
            return s_n1
        if self.name == 'sphere_cylindrical':
            return self._feature.from_sphere_centre(s_n1)
        return SphereEllipseMoments.from_ellipse_moments(mu)

    def _L(self, s, s_n1, mu):
        if self.name != 'sphere_s1':
            return self._feature.interaction_matrix(s, self.R_hat)
        O_hat = self.R_hat * s_n1
        return self._feature.interaction_matrix(
            s, EllipseMomentEstimates(mu, limb_plane(O_hat, self.R_hat)))

    def set_desired(self, cTo_star):
        """Fix the desired pose; return ``(s*, L*)`` with the true radius."""
        cO, R = self.target.sphere_in_camera(cTo_star)
        s = self._feature.from_geometry((cO, R))
        if self.name == 'sphere_s1':
            from ..features.spheres import sphere_ellipse_moments
            mu = sphere_ellipse_moments(cO, R, 0.0)
            return s, self._feature.interaction_matrix(
                s, EllipseMomentEstimates(mu, limb_plane(cO, R)))
        return s, self._feature.interaction_matrix(s, R)

    def from_truth(self, cTo):
        """``s`` from the true sphere."""
        return self._feature.from_geometry(self.target.sphere_in_camera(cTo))

    def compute_truth(self, cTo):
        """``(s, L)`` from ground-truth geometry."""
        cO, R = self.target.sphere_in_camera(cTo)
        s = self._feature.from_geometry((cO, R))
        mu = None
        if self.name == 'sphere_s1':
            from ..features.spheres import sphere_ellipse_moments
            mu = sphere_ellipse_moments(cO, R, 0.0)
        return s, self._L(s, cO / R, mu)

    def compute(self, meas, camera, cTo_true):
        """``(s, L)`` from the measured ellipse moments."""
        self.check_camera(camera)
        s_n1, mu = sphere_centre_from_measurement(meas, camera)
        s = self._value_from_centre(s_n1, mu)
        return s, self._L(s, s_n1, mu)


# ------------------------------------------------------------------------ marked spheres
class MarkedSphereControlFamily(ControlFamily):
    """Marked-sphere families (thesis §3.4): s_n, Cowan's s_cc, (c*t_c/R, θu)."""

    _CLASSES = {'marked_sphere_sn': MarkedSphereSn, 'marked_sphere_cowan': MarkedSphereCowan,
                'marked_sphere_translation': MarkedSphereTranslation}

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, **_):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        if name == 'marked_sphere_cowan' and target.type != 'cc_sphere':
            raise ValueError('marked_sphere_cowan (s_cc) needs a cc_sphere target')
        self._feature: Feature | None = None

    @property
    def feature(self) -> Feature:
        """Return the feature-library object (built from the desired image)."""
        if self._feature is None:
            raise FeatureError('the marked-sphere features need set_desired() first')
        return self._feature

    def labels(self) -> tuple[str, ...]:
        """Return the component names (known without a desired pose)."""
        return {'marked_sphere_sn': ('Ox/R', 'Oy/R', 'Oz/R', 'tux', 'tuy', 'tuz'),
                'marked_sphere_translation': ('tx/R', 'ty/R', 'tz/R', 'tux', 'tuy', 'tuz'),
                'marked_sphere_cowan': ('r', 'osx', 'osy', 'osz', 'zeta_x', 'zeta_y',
                                        'zeta_z')}[self.name]

    @property
    def R_hat(self) -> float:
        """Return the radius used in ``L`` (``radius.estimate``, 0 = the true radius)."""
        return self.radius_estimate or self.target.radius

    def set_desired(self, cTo_star):
        """Fix the desired pose; return ``(s*, L*)`` with the true radius."""
        view = self.target.view(cTo_star)
        self._feature = self._CLASSES[self.name].from_desired(view)
        s = self._feature.from_geometry(view)
        return s, self._feature.interaction_matrix(s, self.target.radius)

    def from_truth(self, cTo):
        """``s`` from the true marked sphere."""
        return self.feature.from_geometry(self.target.view(cTo))

    def compute_truth(self, cTo):
        """``(s, L)`` from ground-truth geometry."""
        s = self.from_truth(cTo)
        return s, self.feature.interaction_matrix(s, self.R_hat)

    def compute(self, meas, camera, cTo_true):
        """``(s, L)`` from the sphere moments and the two marks."""
        s_n1, _ = sphere_centre_from_measurement(meas, camera)
        uv, valid = meas.points(2, prefix='mark')
        if not valid.all():
            raise FeatureError('a mark is lost')
        ps = camera.lift(uv)
        kind = 'cc' if self.target.type == 'cc_sphere' else 'special'
        s = self.feature.from_image(MarkedSphereImage(s_n1, ps[0], ps[1], kind))
        return s, self.feature.interaction_matrix(s, self.R_hat)


def make_family(name: str, target: Target, **kw) -> ControlFamily:
    """Build the control family ``name`` for ``target`` (see :data:`FAMILIES`)."""
    kind = KIND_OF.get(name)
    if kind is None:
        raise ValueError(f'unknown feature family {name!r}; expected one of {FAMILIES}')
    return FAMILY_CLASS_OF_KIND[kind](name, target, **kw)


#: the :class:`ControlFamily` class of each target kind (extended by the other target kinds)
FAMILY_CLASS_OF_KIND = {'points': PointControlFamily, 'sphere': SphereControlFamily,
                        'marked_sphere': MarkedSphereControlFamily}

# the circle families subclass ControlFamily, so they are imported last; the module
# registers itself in FAMILY_CLASS_OF_KIND (whichever of the two is imported first)
from . import circle_families  # noqa: E402,F401,I100,I202
from . import line_families  # noqa: E402,F401,I100,I202 - registers itself the same way
from . import region_families  # noqa: E402,F401,I100,I202 - registers itself the same way
from . import image_moment_families  # noqa: E402,F401,I100,I202 - after region_families
