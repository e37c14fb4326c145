"""
Stage 0: the simulated robot and camera (what the ``sim_robot`` node wraps).

A free-flying camera (:class:`sim.robots.FreeFlyingCamera`, exact
integration of the camera-frame twist), a unicycle, or a serial arm
(``robot.type: arm``, :class:`arm.simulated.SimulatedArm`, driven by joint
velocities) looking at the scenario's target,
rendered through the configured camera model (:class:`sim.render.Renderer`):
perspective, unified catadioptric or fish-eye.  The camera the other stages
are told about (the published CameraInfo) may carry calibration errors
(``camera_info.error``), as in the thesis's robustness runs.
"""

from __future__ import annotations

from typing import Any, Mapping

import cv2
import numpy as np

from ..arm.config import ArmSetup
from ..cameras.base import CameraModel
from ..cameras.calibration_error import with_calibration_error
from ..cameras.factory import make_camera
from ..geometry.se3 import inv, pose_error, pose_from_tu
from ..kinds import make_target
from ..scenarios.typed import (CameraConfig, FeaturesConfig, RenderConfig, RobotConfig,
                               TargetConfig)
from ..sim.render import Renderer
from ..sim.robots import FreeFlyingCamera, UnicycleRobot
from ..sim.scene import PointSet
from ..sim.textured_plane import TexturedPlaneRenderer

_UNIFIED = ('unified', 'paracatadioptric', 'hyperbolic')


def camera_spec(c: CameraConfig) -> dict:
    """Return the :func:`~vs_ros.core.cameras.factory.make_camera` spec of a camera part."""
    model = c.model
    spec = {'model': model, 'fu': c.fu, 'fv': c.fv, 'width': c.width, 'height': c.height}
    if c.u0 >= 0:
        spec['u0'] = c.u0
    if c.v0 >= 0:
        spec['v0'] = c.v0
    if model in _UNIFIED:
        if c.xi >= 0 and model != 'paracatadioptric':
            spec['xi'] = c.xi
        if c.phi > 0:
            spec['phi'] = c.phi
        if c.dead_zone_px > 0:
            spec['dead_zone_px'] = c.dead_zone_px
    if model in ('fisheye', 'equidistant'):
        k = [float(x) for x in c.k]
        if any(k):
            spec['k'] = k
    if c.max_angle > 0 and model != 'perspective':
        spec['max_angle'] = c.max_angle
    return spec


def camera_spec_from_params(p: Mapping[str, Any]) -> dict:
    """Return the camera spec of ``camera.*`` parameters (parsed into :class:`CameraConfig`)."""
    return camera_spec(CameraConfig.from_params(p))


def camera_from_params(p: Mapping[str, Any]) -> CameraModel:
    """Return the true camera model from ``camera.*`` parameters (−1 principal point = centre)."""
    return make_camera(camera_spec_from_params(p))


def estimated_camera(true_camera: CameraModel, c: CameraConfig) -> CameraModel:
    """Return the camera the nodes are told about: the part's ``info_error`` applied."""
    e = [float(x) for x in c.info_error]
    if not any(e):
        return true_camera
    return with_calibration_error(true_camera, fu=e[0], fv=e[1], u0=e[2], v0=e[3])


def pose_param(values) -> np.ndarray:
    """Return ``cTo`` from a ``[tx, ty, tz, θux, θuy, θuz]`` parameter."""
    v = np.asarray(values, dtype=float)
    return pose_from_tu(v[:3], v[3:])


class SimulationStage:
    """
    Robot + renderer; the world frame is the target (object) frame.

    Built from the typed scenario parts (:mod:`~vs_ros.core.scenarios.typed`):
    the camera, the target, the robot and the rendering, and the desired pose
    ``cTo*`` (``[t, θu]``); :meth:`from_params` parses a ``sim_robot``
    parameter mapping into them at the boundary.
    """

    def __init__(self, camera: CameraConfig, target: TargetConfig, robot: RobotConfig,
                 render: RenderConfig, desired_pose, arm: ArmSetup | None = None):
        """
        Build the camera models, the target, the robot and the renderer(s).

        ``arm``: the arm setup of ``robot.type: arm`` (:meth:`ArmSetup.from_params`).
        """
        self.camera = make_camera(camera_spec(camera))
        self.camera_estimate = estimated_camera(self.camera, camera)
        self.target = make_target(target)
        self.oTc_desired = inv(pose_param(desired_pose))
        limits = {'max_linear': robot.limits_max_linear or None,
                  'max_angular': robot.limits_max_angular or None}
        self.arm = None
        if robot.type == 'arm':
            if arm is None:
                raise ValueError('robot.type arm needs the arm.* parameters (arm.model, ...)')
            self.arm = arm
            self.robot = arm.simulator()
            self.robot_dof = None
        elif robot.type == 'unicycle':
            x, y, yaw = robot.base_pose
            h, tilt, azimuth = robot.mount
            self.robot = UnicycleRobot(x, y, yaw, bTc=UnicycleRobot.mount(h, tilt, azimuth),
                                       **limits)
            self.robot_dof = tuple(int(i) for i in robot.dof)
        else:
            self.robot = FreeFlyingCamera(inv(pose_param(robot.initial_pose)), **limits)
            self.robot_dof = None
        opts = {'supersample': render.supersample}
        if self.target.kind == 'tags':      # axis-aligned tag edges resolved to 1/s² px
            opts['sample_pattern'] = 'rooks'
        mark = render.mark_radius_px
        self._mark_renderer = None
        scene = self.target.scene_object
        if self.target.kind == 'texture':      # photometric: bilinear texture reads
            gain, offset = render.lighting
            occ = [float(x) for x in render.occluder]
            self.renderer = TexturedPlaneRenderer(
                self.camera, scene, gain=gain, offset=offset,
                occluder=occ if len(occ) == 5 else None, **self.target.render_options)
        elif self.target.kind == 'points' and mark > 0 and self.target.n_points > 1:
            # point 0 is drawn larger (the target's mark): two renderers, composited
            pts = self.target.points_o
            self.renderer = Renderer(self.camera, PointSet(pts[1:], scene.radius),
                                     dot_radius_px=render.dot_radius_px, **opts)
            self._mark_renderer = Renderer(self.camera, PointSet(pts[:1], scene.radius),
                                           dot_radius_px=mark, rays=self.renderer.rays, **opts)
        else:
            self.renderer = Renderer(self.camera, scene,
                                     dot_radius_px=render.dot_radius_px, **opts)
        self.noise_sigma = render.noise_sigma
        self.blur_sigma = render.blur_sigma
        self._dots_only = self.renderer.dots_only() and (
            self._mark_renderer is None or self._mark_renderer.dots_only())
        self._rng = np.random.default_rng(render.seed)
        self.steps = 0

    @classmethod
    def from_params(cls, p: Mapping[str, Any]) -> 'SimulationStage':
        """Parse ``sim_robot`` parameters into the typed parts (validated once) and build."""
        robot = RobotConfig.from_params(p)
        return cls(CameraConfig.from_params(p), TargetConfig.from_params(p),
                   robot, RenderConfig.from_params(p),
                   FeaturesConfig.from_params(p).desired_pose, arm_setup(p, robot))

    def configure(self, render: RenderConfig, robot: RobotConfig) -> None:
        """
        Apply the live-changeable settings of typed parts (the node's live updates).

        The image noise (``render.noise_sigma``) and the velocity limits
        (``limits.*``; 0 = unlimited); the other fields shape the camera,
        the scene or the robot and are fixed at construction.
        """
        self.noise_sigma = render.noise_sigma
        if self.arm is not None:        # joint limits: the arm's own
            return
        self.robot.max_linear = robot.limits_max_linear or None
        self.robot.max_angular = robot.limits_max_angular or None

    @property
    def pose(self) -> np.ndarray:
        """Camera pose ``oTc`` in the world (target) frame."""
        return self.robot.pose

    def render(self) -> np.ndarray:
        """Render the current image (mono8): blur ``blur_sigma`` px, then noise ``noise_sigma``."""
        if self.blur_sigma <= 0 and self.noise_sigma <= 0 and self._dots_only:
            return self._render_dots_mono8()
        img = self.renderer.render_float(self.robot.pose)
        if self._mark_renderer is not None:
            self._mark_renderer.draw_dots_max(img, self.robot.pose)
        if self.blur_sigma > 0:         # defocus / motion, before the sensor noise
            img = cv2.GaussianBlur(img, (0, 0), self.blur_sigma, borderType=cv2.BORDER_REPLICATE)
        if self.noise_sigma > 0:
            img = img + self._rng.normal(0.0, self.noise_sigma, img.shape)
        # round half to even and clip to [0, 255]: np.clip(np.rint(img), 0, 255), one pass
        return cv2.add(img, 0.0, dtype=cv2.CV_8U)

    def _render_dots_mono8(self) -> np.ndarray:
        """
        :meth:`render` of a scene of dots without blur or noise, bit for bit, in uint8.

        The float path fills a whole float64 image with the background, composites the
        dots (the mark by a per-pixel maximum) and rounds the whole image to uint8 — three
        passes over 2.4 MB at 640×480 for a few hundred touched pixels.  Here only the
        dots' pixels are computed, with the same operations in the same order, and the
        rest of the image is the rounded background (docs/PERFORMANCE.md §7.7).
        """
        r, m = self.renderer, self._mark_renderer
        pose = self.robot.pose
        bg = r.background
        # render_float: img = bg, img[px] = img[px]·(1 − alpha) + colour
        hit = r.dot_pixels(pose)
        px, val = (np.zeros(0, dtype=np.intp), np.zeros(0)) if hit is None else (
            hit[0], np.full(hit[0].size, bg) * (1 - hit[1]) + hit[2])
        rest = bg
        if m is not None:
            # draw_dots_max: img = max(img, bg_m), img[pm] = max(img[pm], bg_m·(1 − am) + cm)
            bg_m = m.background
            rest = float(np.maximum(bg, bg_m))
            val = np.maximum(val, bg_m)
            mhit = m.dot_pixels(pose)
            if mhit is not None:
                pm = mhit[0]
                union = np.union1d(px, pm)
                full = np.full(union.size, rest)
                full[np.searchsorted(union, px)] = val
                at = np.searchsorted(union, pm)
                full[at] = np.maximum(full[at], bg_m * (1 - mhit[1]) + mhit[2])
                px, val = union, full
        # saturate_cast<uchar> as cv2.add(img, 0.0, dtype=CV_8U) does on the whole image
        out = np.full(r.height * r.width, _to_mono8(np.array([rest]))[0], dtype=np.uint8)
        if px.size:
            out[px] = _to_mono8(val)
        return out.reshape(r.height, r.width)

    def step(self, twist: np.ndarray, dt: float) -> np.ndarray:
        """
        Apply a camera twist for ``dt`` seconds (exact); return the new pose.

        An arm (``robot.type: arm``) takes joint velocities instead (rad/s, one per joint).
        """
        self.steps += 1
        if self.arm is not None:
            return self.robot.step(twist, dt)
        if self.robot_dof is not None:      # the base realises two camera DOF (thesis §3.1)
            twist = np.asarray(twist, dtype=float)
            if twist.shape != (6,) or not np.isfinite(twist).all():
                raise ValueError(f'twist must be 6 finite values, got {twist!r}')
            return self.robot.camera_step(twist[list(self.robot_dof)], dt, self.robot_dof)
        return self.robot.step(twist, dt)

    def pose_error(self) -> tuple[float, float]:
        """Return the translation (m) and rotation (rad) error to the desired pose."""
        return pose_error(self.robot.pose, self.oTc_desired)


def arm_setup(p: Mapping[str, Any], robot: RobotConfig | None = None) -> ArmSetup | None:
    """Return the :class:`ArmSetup` of ``sim_robot`` parameters with ``robot.type: arm``."""
    robot = RobotConfig.from_params(p) if robot is None else robot
    return ArmSetup.from_params(p) if robot.type == 'arm' else None


def _to_mono8(values: np.ndarray) -> np.ndarray:
    """Round half to even and clip to [0, 255] (``saturate_cast<uchar>``), flat ``(N,)``."""
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    n = v.size
    # one spare entry: OpenCV takes a (1, 1) array for a scalar and returns 4 values
    col = np.zeros((n + 1, 1))
    col[:n, 0] = v
    return cv2.add(col, 0.0, dtype=cv2.CV_8U).reshape(-1)[:n]
