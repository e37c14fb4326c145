"""
Stage 0: the simulated robot and camera (what the ``sim_robot`` node wraps).

A free-flying camera (:class:`sim.robots.FreeFlyingCamera`, exact
integration of the camera-frame twist) looking at the scenario's target,
rendered through the configured camera model (:class:`sim.render.Renderer`).
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..cameras.base import CameraModel
from ..cameras.factory import make_camera
from ..geometry.se3 import inv, pose_error, pose_from_tu
from ..scenarios.target import target_point_set
from ..sim.render import Renderer
from ..sim.robots import FreeFlyingCamera
from ..sim.scene import PointSet


def camera_from_params(p: Mapping[str, Any]) -> CameraModel:
    """Return the true camera model from ``camera.*`` parameters (−1 principal point = centre)."""
    spec = {'model': p['camera.model'], 'fu': p['camera.fu'], 'fv': p['camera.fv'],
            'width': p['camera.width'], 'height': p['camera.height']}
    if p['camera.u0'] >= 0:
        spec['u0'] = p['camera.u0']
    if p['camera.v0'] >= 0:
        spec['v0'] = p['camera.v0']
    return make_camera(spec)


def pose_param(values) -> np.ndarray:
    """``cTo`` from a ``[tx, ty, tz, θux, θuy, θuz]`` parameter."""
    v = np.asarray(values, dtype=float)
    return pose_from_tu(v[:3], v[3:])


class SimulationStage:
    """Robot + renderer; the world frame is the target (object) frame."""

    def __init__(self, params: Mapping[str, Any]):
        p = params
        self.camera = camera_from_params(p)
        self.target = target_point_set(p)
        self.oTc_desired = inv(pose_param(p['desired_pose']))
        self.robot = FreeFlyingCamera(inv(pose_param(p['initial_pose'])),
                                      max_linear=p['limits.max_linear'] or None,
                                      max_angular=p['limits.max_angular'] or None)
        mark = p['render.mark_radius_px']
        opts = {'supersample': p['render.supersample']}
        if mark > 0 and len(self.target) > 1:
            # point 0 is drawn larger (the target's mark): two renderers, composited
            plain = PointSet(self.target.points_o[1:], self.target.radius)
            marked = PointSet(self.target.points_o[:1], self.target.radius)
            self.renderer = Renderer(self.camera, plain, dot_radius_px=p['render.dot_radius_px'],
                                     **opts)
            self._mark_renderer = Renderer(self.camera, marked, dot_radius_px=mark, **opts)
        else:
            self.renderer = Renderer(self.camera, self.target,
                                     dot_radius_px=p['render.dot_radius_px'], **opts)
            self._mark_renderer = None
        self.noise_sigma = p['render.noise_sigma']
        self._rng = np.random.default_rng(p['render.seed'])
        self.steps = 0

    @property
    def pose(self) -> np.ndarray:
        """Camera pose ``oTc`` in the world (target) frame."""
        return self.robot.pose

    def render(self) -> np.ndarray:
        """
        Return the current camera image (mono8).

        With Gaussian noise of ``noise_sigma`` grey levels.
        """
        img = self.renderer.render_float(self.robot.pose)
        if self._mark_renderer is not None:
            img = np.maximum(img, self._mark_renderer.render_float(self.robot.pose))
        if self.noise_sigma > 0:
            img = img + self._rng.normal(0.0, self.noise_sigma, img.shape)
        return np.clip(np.rint(img), 0, 255).astype(np.uint8)

    def step(self, twist: np.ndarray, dt: float) -> np.ndarray:
        """Apply a camera twist for ``dt`` seconds (exact); returns the new pose."""
        self.steps += 1
        return self.robot.step(twist, dt)

    def pose_error(self) -> tuple[float, float]:
        """Return the translation (m) and rotation (rad) error to the desired pose."""
        return pose_error(self.robot.pose, self.oTc_desired)
