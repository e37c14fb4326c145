"""Estimated (miscalibrated) models built from true ones (thesis §3.1.2, §3.3, §3.4)."""

from camera_cases import IDS, INTR, MODELS, rays
import numpy as np
import pytest

from vs_ros.core.cameras.calibration_error import (THESIS_CALIBRATION_ERRORS,
                                                   with_calibration_error)
from vs_ros.core.cameras.factory import camera_spec
from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera


@pytest.mark.parametrize('name,cam,max_angle', MODELS, ids=IDS)
def test_zero_error_is_the_same_model(name, cam, max_angle):
    assert camera_spec(with_calibration_error(cam)) == camera_spec(cam)


def test_relative_errors_on_intrinsics():
    est = with_calibration_error(PerspectiveCamera(INTR),
                                 **THESIS_CALIBRATION_ERRORS['sphere_perspective_3.3.2'])
    k = est.intrinsics
    assert k.fu == pytest.approx(INTR.fu * 1.35)
    assert k.fv == pytest.approx(INTR.fv * 0.53)
    assert k.u0 == pytest.approx(INTR.u0 * 0.75)
    assert k.v0 == pytest.approx(INTR.v0 * 1.57)
    assert (k.width, k.height) == (INTR.width, INTR.height)


def test_xi_and_k_errors_change_the_lift():
    true = UnifiedCamera(INTR, 0.8, dead_zone_px=10.0)
    est = with_calibration_error(true, xi=0.1, fu=0.05)
    assert est.xi == pytest.approx(0.88) and est.dead_zone_px == 10.0
    P = rays(np.random.default_rng(0), 100, 2.0)
    uv = true.project(P)
    err = np.linalg.norm(est.lift(uv) - true.lift(uv), axis=1)
    assert err.max() > 1e-2
    with pytest.raises(ValueError, match='xi'):
        with_calibration_error(true, xi=0.3)        # ξ̂ = 1.04 > 1
    fe = with_calibration_error(FisheyeCamera(INTR, (1.0, -0.05)), k=[0.1, -0.2])
    np.testing.assert_allclose(fe.k[:2], [1.1, -0.04])
    with pytest.raises(ValueError, match='no xi'):
        with_calibration_error(PerspectiveCamera(INTR), xi=0.1)
    with pytest.raises(ValueError, match='no k'):
        with_calibration_error(PerspectiveCamera(INTR), k=0.1)
    with pytest.raises(ValueError, match='> -1'):
        with_calibration_error(PerspectiveCamera(INTR), fu=-1.0)


def test_thesis_cases_are_listed():
    assert THESIS_CALIBRATION_ERRORS['point_paracatadioptric_3.1.2'] == {
        'u0': -0.15, 'v0': 0.17, 'fu': 0.10, 'fv': 0.20}
    para = UnifiedCamera(INTR, 1.0)
    for errors in THESIS_CALIBRATION_ERRORS.values():
        assert with_calibration_error(para, **errors).xi == 1.0
