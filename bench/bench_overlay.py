"""
Benchmark of the overlay (issue 16): what one drawn frame costs, and what a frame costs when off.

Run: ``python bench/bench_overlay.py`` (a few seconds).  Per frame of the
45° four-point scenario (640×480) and at 1280×960: ``draw_overlay`` of the
measurement, goal, a 50-frame trail and the status; the feed's cost on a
frame that is not due (trail update only) and with the overlay off.  Floor
measured in the same run: ``cv2.cvtColor`` grey → RGB of the same image (the
copy every overlay starts with) and the numpy call floor.
"""

from __future__ import annotations

import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from machine import floor_line, interleaved, machine_info, numpy_floor, stats  # noqa: E402, I100
from vs_ros.core.kinds import target_shapes  # noqa: E402
from vs_ros.core.scenarios.schema import load_scenario  # noqa: E402
from vs_ros.core.stages.extraction import make_extraction  # noqa: E402
from vs_ros.core.stages.simulation import pose_param, SimulationStage  # noqa: E402
from vs_ros.core.vision.overlay import draw_overlay, OverlayStatus, Trails  # noqa: E402
from vs_ros.core.vision.overlay import shapes_from_measurement  # noqa: E402
from vs_ros.core.vision.overlay_feed import OverlayFeed  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
CONFIG = os.path.join(ROOT, 'config', 'four_points_45deg.yaml')


def _case(scale: int):
    params = load_scenario(CONFIG)
    sim = dict(params['sim_robot'])
    for k in ('camera.width', 'camera.height', 'camera.fu', 'camera.fv'):
        sim[k] = sim[k] * scale
    sim['camera.u0'] = (sim['camera.width'] - 1) / 2
    sim['camera.v0'] = (sim['camera.height'] - 1) / 2
    stage = SimulationStage.from_params(sim)
    img = stage.render()
    fe = params['feature_extractor']
    ext = make_extraction(fe, stage.target, stage.camera, pose_param(fe['desired_pose']))
    meas = ext.process(img)
    desired = target_shapes(stage.target, stage.camera, pose_param(fe['desired_pose']))
    trails = Trails(50)
    shapes = shapes_from_measurement(meas)
    for _ in range(50):
        trails.update(shapes)
    status = OverlayStatus('running', 0.0123, False, False)
    on = OverlayFeed(1e-9, 50)                  # due only on its first frame
    on.frame(0.0, img, meas)
    off = OverlayFeed(0.0)
    return {
        'floor: grey -> RGB copy': lambda: cv2.cvtColor(img, cv2.COLOR_GRAY2RGB),
        'draw_overlay (due frame)': lambda: draw_overlay(img, shapes, desired, trails, status),
        'feed, frame not due': lambda: on.frame(1.0, img, meas),
        'feed, overlay off': lambda: off.frame(1.0, img, meas),
    }, img.shape


def main() -> None:
    """Print the figures with the floors of this run."""
    print(machine_info())
    print(floor_line(numpy_floor()))
    for scale in (1, 2):
        cands, shape = _case(scale)
        res = interleaved(cands, rounds=5, per_round=100)
        floor = float(np.median(res['floor: grey -> RGB copy']))
        print(f'\nimage {shape[1]}x{shape[0]}:')
        for name, t in res.items():
            print(f'  {name:28s} {stats(t, "us", 1e6)}   x{np.median(t) / floor:6.2f} floor')


if __name__ == '__main__':
    main()
