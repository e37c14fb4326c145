"""Photometric servoing closed loops (ViSP's example) and the reduced-system laws."""

import os

import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.control.laws import pinv_solve
from vs_ros.core.control.levenberg_marquardt import DenseLaw, MuSchedule, reduced_system
from vs_ros.core.features.luminance import Luminance, LuminanceSpherical
from vs_ros.core.geometry.se3 import integrate_twist, inv, pose_error, pose_from_tu
from vs_ros.core.sim.textured_plane import load_texture, TexturedPlane, TexturedPlaneRenderer

HERE = os.path.dirname(os.path.abspath(__file__))
KLIMT = os.path.join(HERE, '..', '..', 'data', 'textures', 'Klimt.pgm')
VISP_CAMERA = PerspectiveCamera(Intrinsics(870, 870, 160, 120, 320, 240))
# photometricVisualServoingWithoutVpServo.cpp: cdMo = (0, 0, 1), cMo = (0, 0, 1.2, 15°, −5°, 20°)
O_T_CD = inv(pose_from_tu([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]))
O_T_C0 = inv(pose_from_tu([0.0, 0.0, 1.2], np.radians([15.0, -5.0, 20.0])))


def servo(feature, renderer, law, choice='desired', stop=1e4, max_iterations=600, dt=0.04,
          displacement=None):
    """
    Run ViSP's loop: e = I − I*, stop when Σe² < ``stop``; returns (pose, commands, Σe²).

    ``displacement=(m, rad)``: stop instead when the Gauss–Newton step is that small.
    """
    ref = feature.sample(renderer.render(O_T_CD, lighting=False))
    L_star = feature.interaction_matrix(ref)
    law.set_damping(L_star.T @ L_star if choice == 'desired' else None)
    oTc = O_T_C0
    for k in range(max_iterations):
        s = feature.sample(renderer.render(oTc))
        e = feature.error(s, ref)
        L = None if choice == 'desired' else feature.interaction_matrix(s)
        H, g = reduced_system(choice, L, L_star, e)
        if displacement is None and e @ e < stop:
            return oTc, k, float(e @ e)
        if displacement is not None:
            dt_, dr = DenseLaw.displacement(H, g)
            if dt_ < displacement[0] and dr < displacement[1]:
                return oTc, k, float(e @ e)
        oTc = integrate_twist(oTc, law.twist(H, g, k), dt)
    return oTc, max_iterations, float(e @ e)


#: the Gauss–Newton step's stop rule of the smooth texture: 0.3 mm, 0.03°
STEP_STOP = (3e-4, np.radians(0.03))


def test_visps_photometric_example_converges():
    """λ = 30, μ = 0.01 then 1e-4, Σe² < 1e4: < 1 mm / 0.1° (246 commands measured)."""
    r = TexturedPlaneRenderer(VISP_CAMERA, TexturedPlane(load_texture(KLIMT), (0.6, 0.43)))
    oTc, k, e2 = servo(Luminance(VISP_CAMERA, depth=1.0), r, DenseLaw(30.0, MuSchedule()))
    dt_, dr = pose_error(oTc, O_T_CD)
    assert e2 < 1e4 and k < 600
    assert dt_ < 1e-3 and np.degrees(dr) < 0.1, (k, dt_, np.degrees(dr))


def test_the_procedural_texture_converges_with_the_step_rule():
    """The built-in texture from ViSP's start (no GPL image); ViSP's Σe² rule stops 22 mm short."""
    r = TexturedPlaneRenderer(VISP_CAMERA, TexturedPlane(load_texture('procedural:blobs')))
    oTc, k, e2 = servo(Luminance(VISP_CAMERA, depth=1.0), r, DenseLaw(30.0, MuSchedule()),
                       displacement=STEP_STOP)
    dt_, dr = pose_error(oTc, O_T_CD)
    assert k < 600 and dt_ < 1e-3 and np.degrees(dr) < 0.1, (k, dt_, np.degrees(dr))


def test_luminance_spherical_converges_through_the_fisheye():
    cam = FisheyeCamera(Intrinsics(300, 300, 159.5, 119.5, 320, 240), (1.0,))
    r = TexturedPlaneRenderer(cam, TexturedPlane(load_texture('procedural:blobs'), (0.96, 0.69)))
    oTc, k, e2 = servo(LuminanceSpherical(cam, depth=1.0), r, DenseLaw(30.0, MuSchedule()),
                       displacement=STEP_STOP)
    dt_, dr = pose_error(oTc, O_T_CD)
    assert k < 600
    assert dt_ < 1e-3 and np.degrees(dr) < 0.1, (k, dt_, np.degrees(dr))


def test_a_lighting_change_leaves_a_residual_the_law_cannot_remove():
    """I = 1.1·I_true + 5: Σe² never falls below 1e4 (brightness constancy broken)."""
    r = TexturedPlaneRenderer(VISP_CAMERA, TexturedPlane(load_texture('procedural:blobs')),
                              gain=1.1, offset=5.0)
    oTc, k, e2 = servo(Luminance(VISP_CAMERA), r, DenseLaw(30.0, MuSchedule()),
                       max_iterations=150)
    assert k == 150 and e2 > 1e4


def test_gauss_newton_is_the_pseudo_inverse_law_and_the_schedule_is_vispss():
    rng = np.random.default_rng(0)
    L, Ls, e = rng.normal(size=(200, 6)), rng.normal(size=(200, 6)), rng.normal(size=200)
    for choice, M in (('current', L), ('desired', Ls), ('mean', (L + Ls) / 2)):
        H, g = reduced_system(choice, L, Ls, e)
        v = DenseLaw(2.0).twist(H, g, 0)
        np.testing.assert_allclose(v, -2.0 * pinv_solve(M, e)[0], rtol=1e-9, atol=1e-12)
    mu = MuSchedule()
    assert [mu(k) for k in (0, 88, 89, 500)] == [0.01, 0.01, 1e-4, 1e-4]
    law = DenseLaw(1.0, 0.5)
    H, g = reduced_system('current', L, None, e)
    np.testing.assert_allclose(law.twist(H, g, 3),
                               -np.linalg.solve(0.5 * np.diag(np.diag(H)) + H, g))


def test_bad_laws_are_rejected():
    with pytest.raises(ValueError):
        DenseLaw(0.0)
    with pytest.raises(ValueError):
        MuSchedule(-1.0)
    with pytest.raises(ValueError):
        reduced_system('blend', np.zeros((3, 6)), None, np.zeros(3))
    with pytest.raises(ValueError):
        reduced_system('mean', np.zeros((3, 6)), None, np.zeros(3))
    with pytest.raises(ValueError):
        DenseLaw().twist(np.zeros((6, 6)), np.ones(6), 0)       # singular
    with pytest.raises(ValueError):
        DenseLaw().twist(np.eye(6), np.full(6, np.nan), 0)
