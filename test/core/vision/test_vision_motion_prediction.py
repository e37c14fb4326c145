"""
Tracking through large steps: the gate centred on the position predicted from the commanded twist.

``predict_pixels`` is checked against the exact projection after the motion
(and its first order against ``L v``, thesis 2.1); the extraction stage keeps
the identities of the 90°-symmetric square through a 180° roll in 36° steps
(the first step of the partitioned law at λ = 0.2) with the command, and loses
them without it.
"""

import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.features.points import PointsXY
from vs_ros.core.geometry.se3 import exp_se3, inv, pose_from_tu
from vs_ros.core.kinds.points.extraction import ExtractionStage
from vs_ros.core.sim.render import Renderer
from vs_ros.core.sim.scene import PointSet
from vs_ros.core.vision.motion_prediction import (constellation_size, predict_pixels,
                                                  scaled_distances)

CAM = PerspectiveCamera(Intrinsics(500.0, 500.0, 319.5, 239.5, 640, 480))
SQUARE = np.array([[-0.5, -0.5, 0.0], [0.5, -0.5, 0.0], [0.5, 0.5, 0.0], [-0.5, 0.5, 0.0]])
CTO_STAR = pose_from_tu([0.0, 0.0, 3.0], [0.0, 0.0, 0.0])


def cam_points(cTo):
    return (cTo[:3, :3] @ SQUARE.T).T + cTo[:3, 3]


@pytest.mark.parametrize('twist', [[0, 0, 0, 0, 0, 0.63], [0.1, -0.05, 0.3, 0.05, -0.1, 0.2],
                                   [0, 0, -0.5, 0, 0, -0.63]])
def test_prediction_is_the_exact_image_after_the_motion(twist):
    cTo = pose_from_tu([0.1, -0.1, 2.5], [0.1, 0.0, 0.4])
    P = cam_points(cTo)
    uv = CAM.project(P)
    oTc1 = inv(cTo) @ exp_se3(np.asarray(twist, float))
    truth = CAM.project(cam_points(inv(oTc1)))
    pred = predict_pixels(uv, CAM, np.linalg.norm(P, axis=1), np.asarray(twist, float), 1.0)
    np.testing.assert_allclose(pred, truth, atol=1e-9)


def test_prediction_to_first_order_is_L_v():
    cTo = pose_from_tu([0.1, -0.1, 2.5], [0.1, 0.0, 0.4])
    P = cam_points(cTo)
    uv = CAM.project(P)
    v = np.array([0.1, -0.05, 0.3, 0.05, -0.1, 0.2])
    h = 1e-5
    num = (predict_pixels(uv, CAM, np.linalg.norm(P, axis=1), v, h) - uv) / h
    xy = PointsXY(4)
    sdot = (xy.interaction_matrix(xy.from_geometry(P), P[:, 2]) @ v).reshape(-1, 2) * 500.0
    np.testing.assert_allclose(num, sdot, rtol=1e-3, atol=1e-3)


def test_scaled_distances_follow_the_size():
    ref = CAM.project(cam_points(CTO_STAR))
    near = CAM.project(cam_points(pose_from_tu([0, 0, 1.5], [0, 0, 1.0])))
    d = scaled_distances(near, ref, np.full(4, 3.0))
    np.testing.assert_allclose(d, 1.5, rtol=1e-9)
    assert np.isnan(constellation_size(np.full((4, 2), np.nan)))


def test_bad_input_is_rejected():
    uv = np.zeros((4, 2))
    with pytest.raises(ValueError):
        predict_pixels(uv, CAM, np.ones(4), np.full(6, np.nan), 1.0)
    with pytest.raises(ValueError):
        predict_pixels(uv, CAM, np.ones(4), np.zeros(6), -1.0)
    stage = ExtractionStage(4, CAM.project(cam_points(CTO_STAR)), camera=CAM,
                            reference_distances=np.full(4, 3.0))
    with pytest.raises(ValueError):
        stage.command([0, 0, 0, 0, 0, np.inf], 1.0)
    assert stage._command is None


def _frames(rolls):
    """Render frames of the square (point 0 marked) rolled by each angle about the axis."""
    dots = Renderer(CAM, PointSet(SQUARE[1:], 0.02), dot_radius_px=4.0, supersample=2)
    mark = Renderer(CAM, PointSet(SQUARE[:1], 0.02), dot_radius_px=6.0, supersample=2,
                    rays=dots.rays)
    out = []
    for r in rolls:
        oTc = inv(pose_from_tu([0, 0, 3.0], [0, 0, r]))
        img = dots.render_float(oTc)
        mark.draw_dots_max(img, oTc)
        out.append((np.clip(np.rint(img), 0, 255).astype(np.uint8),
                    CAM.project(cam_points(inv(oTc)))))
    return out


# the roll of the partitioned law from 180° at λ = 0.2: 180 · 0.8^k
ROLLS = [np.pi * 0.8 ** k for k in range(12)]


def _stage(initial='marked'):
    # 'nearest' cannot tell a 180° roll at the first frame: its reference is that frame's truth
    ref = CAM.project(cam_points(CTO_STAR if initial == 'marked'
                                 else pose_from_tu([0, 0, 3.0], [0, 0, ROLLS[0]])))
    return ExtractionStage(4, ref, initial, max_jump_px=40.0, camera=CAM,
                           reference_distances=np.full(4, np.sqrt(9.5)))


@pytest.mark.parametrize('initial', ['marked', 'nearest'])
def test_identities_stay_right_through_180_deg_with_the_command(initial):
    stage = _stage(initial)
    frames = _frames(ROLLS)
    for k, (img, truth) in enumerate(frames):
        if k:       # the camera rolls by −Δγ about its axis (the target's roll goes down)
            stage.command([0, 0, 0, 0, 0, ROLLS[k - 1] - ROLLS[k]], 1.0)
        m = stage.process(img)
        assert stage.last.valid.all(), (k, stage.last.reason)
        np.testing.assert_allclose(m.values.reshape(-1, 2), truth, atol=0.3)


def test_without_the_command_the_first_36_deg_step_is_lost():
    stage = _stage('nearest')         # no mark to re-identify the dots
    frames = _frames(ROLLS[:2])
    stage.process(frames[0][0])
    stage.process(frames[1][0])
    assert not stage.last.valid.all()


def test_a_marked_target_is_re_identified_after_an_unannounced_step():
    stage = _stage('marked')
    frames = _frames(ROLLS[:2])
    stage.process(frames[0][0])
    m = stage.process(frames[1][0])
    assert stage.last.valid.all() and stage.last.status == 'init'
    np.testing.assert_allclose(m.values.reshape(-1, 2), frames[1][1], atol=0.3)
