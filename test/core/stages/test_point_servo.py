"""The fused point IBVS step gives the staged path's result (features → L → ServoStage)."""

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.control.status import ServoStatus
from vs_ros.core.features.points import PointsXY
from vs_ros.core.scenarios.runner import run_closed_loop
from vs_ros.core.scenarios.schema import load_scenario
from vs_ros.core.stages.control_features import FeatureSample
from vs_ros.core.stages.point_servo import point_monomial_map, point_monomials, PointServo
from vs_ros.core.stages.servo import ServoStage

CAM = PerspectiveCamera(Intrinsics(520.0, 480.0, 321.5, 238.0))
LAWS = ('current', 'desired', 'mean', 'blend')


def _staged(law, uv_star, Z_star, uv, Z, **opts):
    fam = PointsXY(len(uv_star))
    st_ = ServoStage(law=law, lam=0.5, **opts)
    s_star = fam.from_image(CAM.pixel_to_metric(uv_star))
    st_.set_desired(FeatureSample(fam.labels(), s_star, fam.interaction_matrix(s_star, Z_star)))
    s = fam.from_image(CAM.pixel_to_metric(uv))
    return st_.step(FeatureSample(fam.labels(), s, fam.interaction_matrix(s, Z)))


def test_monomial_map_gives_the_point_interaction_matrix_and_error():
    rng = np.random.default_rng(0)
    uv = rng.uniform(0, 640, (5, 2))
    Z = rng.uniform(0.5, 3.0, 5)
    k = CAM.intrinsics
    M = point_monomial_map(k.fu, k.fv, k.u0, k.v0)
    W = (point_monomials(uv, Z) @ M).reshape(10, 7)
    fam = PointsXY(5)
    s = fam.from_image(CAM.pixel_to_metric(uv))
    np.testing.assert_allclose(W[:, 0], s, rtol=0, atol=1e-14)
    np.testing.assert_allclose(W[:, 1:], fam.interaction_matrix(s, Z), rtol=0, atol=1e-13)


@settings(max_examples=200, deadline=None)
@given(law=st.sampled_from(LAWS), n=st.integers(3, 9), seed=st.integers(0, 2 ** 31),
       scale=st.floats(1e-6, 50.0), limits=st.booleans())
def test_fused_step_equals_the_staged_step(law, n, seed, scale, limits):
    rng = np.random.default_rng(seed)
    uv_star = rng.uniform(50, 600, (n, 2))
    Z_star = rng.uniform(0.5, 3.0, n)
    uv = uv_star + rng.normal(0, scale, (n, 2))
    Z = Z_star * rng.uniform(0.7, 1.4, n)
    opts = {'max_linear': 0.05, 'max_angular': 0.1} if limits else {}
    ref = _staged(law, uv_star, Z_star, uv, Z, **opts)
    ps = PointServo(CAM, uv_star, Z_star, law=law, lam=0.5, **opts)
    out = ps.step(uv, Z)
    assert (out.status, out.reason, out.rank) == (ref.status, ref.reason, ref.rank)
    # x = (u − u0)/f is rounded differently from a·u + c: ~1e-16 absolute in s − s*
    np.testing.assert_allclose(out.twist, ref.twist, rtol=1e-9, atol=1e-13)
    np.testing.assert_allclose(out.error_norm, ref.error_norm, rtol=1e-12, atol=1e-14)
    if np.isfinite(ref.cond):
        np.testing.assert_allclose(out.cond, ref.cond, rtol=1e-9)
    again = ps.step(uv, Z)                      # the work arrays carry no state
    np.testing.assert_array_equal(again.twist, out.twist)


@pytest.mark.parametrize('bad, reason', [
    (lambda uv, Z: (uv[:-1], Z), 'shape'),
    (lambda uv, Z: (uv, Z[:-1]), 'depth'),
    (lambda uv, Z: (uv, np.r_[Z[:-1], -1.0]), 'depth'),
    (lambda uv, Z: (uv, np.r_[Z[:-1], np.nan]), 'depth'),
    (lambda uv, Z: (np.where(np.arange(8).reshape(4, 2) == 3, np.nan, uv), Z), 'NaN'),
    (lambda uv, Z: (np.where(np.arange(8).reshape(4, 2) == 0, np.inf, uv), Z), 'NaN'),
])
def test_bad_input_gives_zero_twist_and_a_reason(bad, reason):
    uv_star = np.array([[200.0, 150.0], [420.0, 160.0], [430.0, 330.0], [210.0, 340.0]])
    ps = PointServo(CAM, uv_star, 1.0, law='current')
    good = ps.step(uv_star + 5.0, 1.2)
    assert good.status is ServoStatus.RUNNING and np.abs(good.twist).max() > 0
    out = ps.step(*bad(uv_star + 5.0, np.full(4, 1.2)))
    assert out.status is ServoStatus.FEATURES_LOST and reason in out.reason
    assert not np.any(out.twist)
    assert np.array_equal(ps.step(uv_star + 5.0, 1.2).twist, good.twist)   # no state kept


def test_fused_step_needs_a_perspective_camera_and_points():
    from vs_ros.core.cameras.factory import make_camera
    with pytest.raises(ValueError, match='perspective'):
        PointServo(make_camera({'model': 'paracatadioptric', 'fu': 200.0}), np.zeros((4, 2)), 1.0)
    with pytest.raises(ValueError, match='pixels'):
        PointServo(CAM, np.zeros(4), 1.0)


def test_fused_loop_converges_from_the_45_degree_scenario_like_the_staged_loop():
    from vs_ros.core.geometry.se3 import exp_se3, inv, pose_error
    from vs_ros.core.kinds import make_target
    from vs_ros.core.stages.simulation import camera_from_params, pose_param
    p = load_scenario('config/four_points_45deg.yaml')
    cam = camera_from_params(p['sim_robot'])
    Po = make_target(p['spherical_features']).points_o
    cTo_star = pose_param(p['spherical_features']['desired_pose'])

    def view(cTo):
        P = Po @ cTo[:3, :3].T + cTo[:3, 3]
        return cam.project(P), P[:, 2]

    ps = PointServo(cam, *view(cTo_star), law=p['controller']['law'],
                    lam=p['controller']['lambda'], convergence_tolerance=1e-6)
    oTc = inv(pose_param(p['sim_robot']['initial_pose']))
    for i in range(400):
        out = ps.step(*view(inv(oTc)))
        if out.status is ServoStatus.CONVERGED:
            break
        oTc = oTc @ exp_se3(out.twist * p['sim_robot']['dt'])
    t_err, r_err = pose_error(inv(oTc), cTo_star)
    staged = run_closed_loop(p)
    assert out.status is ServoStatus.CONVERGED
    assert t_err < 1e-4 and r_err < 1e-4
    assert abs(i - staged.iterations) <= 0.2 * staged.iterations + 3


def test_law_changed_on_the_stage_is_followed():
    rng = np.random.default_rng(5)
    uv_star = rng.uniform(50, 600, (5, 2))
    Z_star = rng.uniform(0.5, 3.0, 5)
    uv = uv_star + rng.normal(0, 4.0, (5, 2))
    Z = Z_star * 1.1
    ps = PointServo(CAM, uv_star, Z_star, law='current', lam=0.5)
    for law in ('mean', 'blend', 'desired', 'current', 'mean'):
        ps.stage.configure(law=law, blend_k=0.3)
        ref = _staged(law, uv_star, Z_star, uv, Z, blend_k=0.3)
        out = ps.step(uv, Z)
        np.testing.assert_allclose(out.twist, ref.twist, rtol=1e-9, atol=1e-13)
        assert out.status == ref.status
    ps.stage.configure(dof=(0, 1, 2, 5), law='mean')           # a DOF subset: raw L path
    ref = _staged('mean', uv_star, Z_star, uv, Z, dof=(0, 1, 2, 5))
    np.testing.assert_allclose(ps.step(uv, Z).twist, ref.twist, rtol=1e-9, atol=1e-13)


def test_stage_given_other_desired_features_gives_zero_twist():
    uv_star = np.array([[200.0, 150.0], [420.0, 160.0], [430.0, 330.0], [210.0, 340.0]])
    ps = PointServo(CAM, uv_star, 1.0)
    ps.stage.set_desired(FeatureSample(('a', 'b', 'c', 'd', 'e', 'f'), np.zeros(6), np.eye(6)))
    out = ps.step(uv_star, 1.0)
    assert out.status is ServoStatus.FEATURES_LOST and not np.any(out.twist)
    ps.set_desired(uv_star, 1.0)
    assert ps.step(uv_star + 1.0, 1.0).status is ServoStatus.RUNNING
