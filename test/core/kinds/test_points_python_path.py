"""
The point families' plain-Python path (the nodes' every frame, issue 18) is the numpy path.

``PointControlFamily.compute`` takes ``_compute_py`` for every point family with up
to 8 points on a camera with a scalar lift: it must be taken there (a fast path that
silently falls back is no fast path), give the numpy path's ``s`` and ``L`` for every
depth source, and leave every case the numpy path rejects to it, so that the same
error is raised.
"""

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera
from vs_ros.core.features.base import FeatureError
from vs_ros.core.geometry import se3
from vs_ros.core.kinds import make_family
from vs_ros.core.kinds.base.target import Target
from vs_ros.core.kinds.points.families import (_ONE_PASS, _PY_IMAGE_PLANE, _PY_SPHERE_POINTS,
                                               PointControlFamily)
from vs_ros.core.sim.scene import PointSet
from vs_ros.core.vision.measurement import Measurement

INTR = Intrinsics(610.0, 590.0, 321.5, 243.0, 640, 480)
PERSPECTIVE = PerspectiveCamera(INTR)
UNIFIED = UnifiedCamera(INTR, 0.8)
FAMILIES = _PY_IMAGE_PLANE + _ONE_PASS + _PY_SPHERE_POINTS
#: the segment families take two points
PAIRS = ('point_pair_segment', 'point_pair_normalised', 'point_pair_distance_orientation')
SOURCES = ('ground_truth', 'desired', 'constant')
DESIRED = se3.pose_from_tu([0.01, -0.02, 0.7], [0.0, 0.0, 0.1])


def _camera(family):
    # the image-plane families need the perspective camera; the sphere ones take any
    return PERSPECTIVE if family in PointControlFamily.perspective_only else UNIFIED


def _setup(family, source, n, seed, constant=0.9):
    rng = np.random.default_rng(seed)
    n = 2 if family in PAIRS else max(n, 3) if family == 'point_cloud' else n
    P = np.column_stack([rng.uniform(-0.15, 0.15, (n, 2)), rng.uniform(-0.05, 0.05, n)])
    target = Target('points', 'points', PointSet(P))
    fam = make_family(family, target, depth_source=source, depth_constant=constant,
                      xi=UNIFIED.xi if family == 'point_catadioptric' else 0.0)
    fam.configure(source, constant, 0.0, 1.1)           # depth.scale k = 1.1
    fam.set_desired(DESIRED)
    cTo = se3.pose_from_tu(DESIRED[:3, 3] + rng.uniform(-0.05, 0.05, 3),
                           rng.uniform(-0.3, 0.3, 3))
    cam = _camera(family)
    uv = cam.project(target.camera_points(cTo))
    labels = tuple(f'p{i}.{c}' for i in range(n) for c in 'uv')
    return fam, cam, cTo, Measurement(labels, uv.reshape(-1), np.ones(2 * n))


def _numpy_path(fam, meas, cam, cTo, monkeypatch):
    with monkeypatch.context() as m:
        m.setattr(fam, '_compute_py', lambda *a: None)
        return fam.compute(meas, cam, cTo)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), family=st.sampled_from(FAMILIES),
       source=st.sampled_from(SOURCES), n=st.integers(1, 8))
def test_python_path_is_taken_and_equals_the_numpy_path(seed, family, source, n,
                                                        monkeypatch_module):
    fam, cam, cTo, meas = _setup(family, source, n, seed)
    fast = fam._compute_py(meas, cam, cTo)
    assert fast is not None, 'the fast path fell back on a regular frame'
    s, L = fam.compute(meas, cam, cTo)
    assert np.array_equal(s, fast[0]) and np.array_equal(L, fast[1])   # compute() took it
    s_np, L_np = _numpy_path(fam, meas, cam, cTo, monkeypatch_module)
    assert s.shape == s_np.shape and L.shape == L_np.shape
    np.testing.assert_allclose(s, s_np, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(L, L_np, rtol=1e-12, atol=1e-13)


@pytest.fixture(scope='module')
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as m:
        yield m


@pytest.mark.parametrize('family', FAMILIES)
def test_a_lost_dot_is_left_to_the_numpy_path_and_named(family):
    fam, cam, cTo, meas = _setup(family, 'ground_truth', 4, 1)
    for bad in ('nan', 'inf', 'quality'):
        v, q = meas.values.copy(), meas.quality.copy()
        if bad == 'quality':
            q[3] = 0.0
        else:
            v[3] = float(bad)
        m = Measurement(meas.labels, v, q)
        assert fam._compute_py(m, cam, cTo) is None
        with pytest.raises(FeatureError, match=r'point\(s\) 1 lost'):
            fam.compute(m, cam, cTo)


@pytest.mark.parametrize('family', FAMILIES)
def test_estimates_the_numpy_path_rejects_raise_its_error(family, monkeypatch):
    # ground truth without a pose
    fam, cam, cTo, meas = _setup(family, 'ground_truth', 4, 2)
    assert fam._compute_py(meas, cam, None) is None
    with pytest.raises(FeatureError, match='no camera pose'):
        fam.compute(meas, cam, None)
    # desired depths that are not > 0 (a desired pose with the target behind the camera)
    fam, cam, cTo, meas = _setup(family, 'desired', 4, 3)
    if fam._estimate == 'Z':
        fam._P_star = fam._P_star * [1.0, 1.0, -1.0]
        fam._P_star_z = fam._P_star[:, 2].tolist()
        assert fam._compute_py(meas, cam, cTo) is None
        with pytest.raises(FeatureError, match='finite and > 0'):
            fam.compute(meas, cam, cTo)
    # desired depths before set_desired
    fam, cam, cTo, meas = _setup(family, 'desired', 4, 4)
    fam._P_star = None
    assert fam._compute_py(meas, cam, cTo) is None
    with pytest.raises(FeatureError, match='before set_desired'):
        fam.compute(meas, cam, cTo)


def test_a_true_point_behind_the_camera_raises_as_the_numpy_path():
    fam, cam, cTo, meas = _setup('point_xy', 'ground_truth', 4, 5)
    flipped = cTo.copy()
    flipped[2, 3] = -flipped[2, 3]                      # the target behind the camera
    assert fam._compute_py(meas, cam, flipped) is None
    with pytest.raises(FeatureError, match='behind the camera'):
        fam.compute(meas, cam, flipped)


def test_more_points_or_a_camera_without_a_scalar_lift_take_the_numpy_path():
    fam, cam, cTo, meas = _setup('point_spherical', 'ground_truth', 9, 6)
    assert fam._compute_py(meas, cam, cTo) is None
    s, L = fam.compute(meas, cam, cTo)
    assert s.shape == (18,) and L.shape == (18, 6) and np.isfinite(L).all()
    fish = FisheyeCamera.equidistant(INTR, 0.9)
    fam, _, cTo, _ = _setup('point_sphere', 'ground_truth', 4, 7)
    uv = fish.project(fam.target.camera_points(cTo))
    meas = Measurement(tuple(f'p{i}.{c}' for i in range(4) for c in 'uv'), uv.reshape(-1),
                       np.ones(8))
    assert fam._compute_py(meas, fish, cTo) is None
    s, _ = fam.compute(meas, fish, cTo)
    np.testing.assert_allclose(s.reshape(4, 3), fish.lift(uv), atol=1e-12)


def test_a_reordered_measurement_is_gathered_by_label():
    fam, cam, cTo, meas = _setup('point_spherical', 'ground_truth', 4, 8)
    order = np.random.default_rng(0).permutation(8)
    shuffled = Measurement(tuple(meas.labels[i] for i in order), meas.values[order],
                           meas.quality[order])
    a, b = fam._compute_py(meas, cam, cTo), fam._compute_py(shuffled, cam, cTo)
    # exact: gathered by label, the same values go through the same operations
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


@pytest.mark.parametrize('family', PAIRS)
def test_a_segment_of_zero_length_is_left_to_the_numpy_path(family):
    from vs_ros.core.features.base import SingularConfiguration
    fam, cam, cTo, meas = _setup(family, 'ground_truth', 2, 9)
    v = meas.values.copy()
    v[2:4] = v[0:2]                                     # both dots on the same pixel
    m = Measurement(meas.labels, v, meas.quality)
    assert fam._compute_py(m, cam, cTo) is None
    with pytest.raises(SingularConfiguration):
        fam.compute(m, cam, cTo)
