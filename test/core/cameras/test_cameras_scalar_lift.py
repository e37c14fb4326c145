"""
The cameras' plain-Python lifts (the nodes' few points per frame) equal the numpy ones.

``pixels_to_metric_py`` and ``lift_pixels_py`` are the same operations as
``pixel_to_metric`` and ``lift``, in the same order: the results are equal bit for
bit, for every model that has a scalar form; the others return None.
"""

from camera_cases import MODELS, rays
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=[m[0] for m in MODELS])
@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), n=st.integers(1, 12))
def test_scalar_lift_is_the_numpy_lift_bit_for_bit(name, cam, max_angle, seed, n):
    rng = np.random.default_rng(seed)
    uv = cam.project(rays(rng, n, max_angle))
    flat = uv.reshape(-1).tolist()
    m = cam.pixels_to_metric_py(flat)
    assert np.array_equal(np.array(m).reshape(n, 2), cam.pixel_to_metric(uv))
    ps = cam.lift_pixels_py(flat)
    if cam.name == 'fisheye':          # no scalar form: the caller takes lift()
        assert ps is None
        return
    assert ps is not None and len(ps) == n
    assert np.array_equal(np.array(ps), cam.lift(uv))


def test_scalar_lift_of_no_points_is_empty():
    cam = MODELS[0][1]
    assert cam.pixels_to_metric_py([]) == [] and cam.lift_pixels_py([]) == []
