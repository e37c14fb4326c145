"""
The simulator's uint8 path for scenes of dots equals its float path, pixel for pixel.

``SimulationStage.render`` draws a scene of dots without blur or noise from the dots'
own pixels (``_render_dots_mono8``) instead of a whole float64 image; the image must
be the float path's exactly — for the perspective, fisheye and catadioptric cameras,
with and without the larger mark of point 0, with dots leaving the image and none in it.
"""

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.geometry import se3
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.sim.robots import FreeFlyingCamera
from vs_ros.core.stages.simulation import _to_mono8, SimulationStage

CONFIGS = ('four_points_45deg.yaml', 'camera_fisheye.yaml', 'camera_paracatadioptric.yaml',
           'unicycle_point.yaml', 'point_pair_segment.yaml')
_STAGES = {}


def _stage(name: str) -> SimulationStage:
    if name not in _STAGES:
        _STAGES[name] = SimulationStage.from_params(dict(load_scenario(f'config/{name}')
                                                         ['sim_robot']))
    return _STAGES[name]


def _both(stage: SimulationStage) -> tuple[np.ndarray, np.ndarray]:
    fast = stage.render()
    stage._dots_only = False            # the float path, as for a blurred or noisy image
    try:
        slow = stage.render()
    finally:
        stage._dots_only = True
    return fast, slow


@pytest.mark.parametrize('name', CONFIGS)
def test_the_scenes_of_dots_take_the_uint8_path(name):
    assert _stage(name)._dots_only
    fast, slow = _both(_stage(name))
    assert fast.dtype == np.uint8 and fast.shape == slow.shape
    assert np.array_equal(fast, slow)
    assert (fast != fast.flat[0]).sum() > 20         # dots are drawn


@settings(max_examples=60, deadline=None)
@given(name=st.sampled_from(CONFIGS), seed=st.integers(0, 2 ** 32 - 1),
       far=st.booleans())
def test_uint8_path_equals_the_float_path_at_any_pose(name, seed, far):
    stage = _stage(name)
    rng = np.random.default_rng(seed)
    robot = stage.robot
    try:
        # a move that keeps some dots in view, or (far) throws them partly or all out
        scale = 1.5 if far else 0.3
        d = se3.pose_from_tu(rng.uniform(-scale, scale, 3) * [0.3, 0.3, 0.2],
                             rng.uniform(-scale, scale, 3))
        stage.robot = FreeFlyingCamera(robot.pose @ d)     # (the unicycle's camera too)
        fast, slow = _both(stage)
        assert np.array_equal(fast, slow)
    finally:
        stage.robot = robot


def test_blur_and_noise_keep_the_float_path():
    stage = SimulationStage.from_params({**load_scenario('config/four_points_45deg.yaml')
                                         ['sim_robot'], 'render.noise_sigma': 2.0})
    a = stage.render()
    stage._dots_only = False
    stage._rng = np.random.default_rng(load_scenario('config/four_points_45deg.yaml')
                                       ['sim_robot'].get('render.seed'))
    b = stage.render()
    assert np.array_equal(a, b)         # the same noisy image: noise is not skipped
    assert len(np.unique(a)) > 10


@pytest.mark.parametrize('n', [0, 1, 2, 3, 4, 5, 17])
def test_the_rounding_of_a_few_pixels_is_opencvs_saturate_cast(n):
    # one touched pixel (a dot at the image's edge) once came back as OpenCV's 4-value
    # scalar: a (1, 1) array is taken for a Scalar
    v = np.array([12.5, 13.5, 255.7, -3.0, 100.4, 0.5, 254.5] * 3)[:n]
    out = _to_mono8(v)
    assert out.dtype == np.uint8 and out.shape == (n,)
    assert np.array_equal(out, np.clip(np.rint(v), 0, 255).astype(np.uint8))
