"""The four pipeline stages: closed loop in the core, and safe outputs on bad input."""

from pathlib import Path

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.control.status import ServoStatus
from vs_ros.core.features.base import FeatureError
from vs_ros.core.geometry import se3
from vs_ros.core.kinds.points.extraction import ExtractionStage
from vs_ros.core.loop.scenario import build_stages, run
from vs_ros.core.scenarios.schema import load_scenario, scenario_parameters
from vs_ros.core.stages.control_features import ControlFeatureStage, FeatureSample
from vs_ros.core.stages.servo import ServoStage
from vs_ros.core.stages.simulation import SimulationStage
from vs_ros.core.vision.measurement import Measurement

ROOT = Path(__file__).resolve().parents[3]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'


def test_core_loop_converges_from_45_degrees_like_the_nodes():
    res = run(load_scenario(CONFIG), max_iterations=300, record=True)
    assert res.converged, res.summary()
    assert res.translation_error < 1e-3 and np.rad2deg(res.rotation_error) < 0.1
    # a proper exponential decay: the error norm decreases monotonically at rate ~λ dt
    e = np.array(res.error_norms)
    assert np.all(np.diff(e) < 0)
    assert e[10] / e[9] == pytest.approx(0.8, abs=0.05)


@pytest.mark.parametrize('law', ['current', 'desired', 'mean', 'blend'])
def test_every_classical_law_converges_at_45_degrees_through_the_image(law):
    params = load_scenario(CONFIG)
    params['controller']['law'] = law
    res = run(params, max_iterations=400)
    assert res.converged, (law, res.summary())


def test_marked_initial_assignment_is_right_at_exactly_45_degrees():
    sim, extract, feats, servo = build_stages(load_scenario(CONFIG))
    meas = extract.process(sim.render())
    uv, valid = meas.points(4)
    assert valid.all()
    truth = sim.camera.project(sim.target.camera_points(se3.inv(sim.pose)))
    assert np.abs(uv - truth).max() < 0.05


def test_unmarked_square_at_45_degrees_cannot_be_assigned_reliably_with_rigid():
    params = load_scenario(CONFIG)
    params['sim_robot']['render.mark_radius_px'] = 0.0
    params['feature_extractor']['tracker.initial'] = 'rigid'
    sim, extract, _, _ = build_stages(params)
    extract.process(sim.render())
    assert extract.last.status == 'ambiguous'


def _sample(n=8):
    L = np.random.default_rng(0).normal(size=(n, 6))
    return FeatureSample(tuple(f'c{i}' for i in range(n)), np.zeros(n), L)


@pytest.mark.parametrize('bad', [
    None,
    FeatureSample(tuple(f'c{i}' for i in range(8)), np.full(8, np.nan), np.ones((8, 6))),
    FeatureSample(tuple(f'c{i}' for i in range(6)), np.zeros(6), np.ones((6, 6))),
    FeatureSample(tuple(f'd{i}' for i in range(8)), np.zeros(8), np.ones((8, 6))),
    FeatureSample(tuple(f'c{i}' for i in range(8)), np.zeros(8), np.full((8, 6), np.inf)),
])
def test_servo_stage_commands_zero_on_lost_or_malformed_features(bad):
    stage = ServoStage()
    stage.set_desired(_sample())
    out = stage.step(bad)
    assert np.all(out.twist == 0) and out.status is ServoStatus.FEATURES_LOST and out.reason
    good = _sample()
    good = FeatureSample(good.labels, good.s + 0.1, good.L)
    assert np.any(stage.step(good).twist != 0)     # no state corrupted by the bad sample


def test_servo_stage_without_desired_features_does_not_move():
    out = ServoStage().step(_sample())
    assert np.all(out.twist == 0) and 'desired' in out.reason


def test_servo_stage_rejects_bad_options_and_keeps_the_old_ones():
    stage = ServoStage(lam=0.3)
    for kw in ({'lam': 0.0}, {'lam': np.nan}, {'law': 'magic'}, {'max_linear': -1.0}):
        with pytest.raises(ValueError):
            stage.configure(**kw)
    assert stage._opts['lam'] == 0.3


def test_servo_stage_twist_is_minus_lambda_pinv_e_and_saturated():
    stage = ServoStage(lam=0.5, max_linear=0.01)
    d = _sample()
    stage.set_desired(d)
    s = FeatureSample(d.labels, d.s + np.linspace(-0.1, 0.1, 8), d.L)
    out = stage.step(s)
    raw = -0.5 * np.linalg.pinv(d.L) @ (s.s - d.s)
    k = min(1.0, 0.01 / np.linalg.norm(raw[:3]))
    assert np.allclose(out.twist, k * raw)


def test_control_feature_stage_reports_lost_points():
    params = scenario_parameters({})
    sim = SimulationStage.from_params(params['sim_robot'])
    stage = ControlFeatureStage('point_xy', sim.target)
    uv = sim.camera.project(sim.target.camera_points(se3.inv(sim.pose)))
    valid = np.array([True, False, True, True])
    with pytest.raises(FeatureError, match='1 lost'):
        stage.compute(Measurement.from_points(uv, valid), sim.camera, sim.pose)
    sample = stage.compute(Measurement.from_points(uv, np.ones(4, bool)), sim.camera, sim.pose)
    P = sim.target.camera_points(se3.inv(sim.pose))
    assert np.allclose(sample.s, (P[:, :2] / P[:, 2:]).ravel(), atol=1e-12)


def test_control_feature_stage_depth_sources():
    params = scenario_parameters({})
    sim = SimulationStage.from_params(params['sim_robot'])
    stage = ControlFeatureStage('point_xy', sim.target, 'constant', 0.8)
    stage.desired(se3.pose_from_tu([0, 0, 3.0], [0, 0, 0]))
    oTc = se3.inv(se3.pose_from_tu([0, 0, 2.5], [0, 0, 0]))
    uv = sim.camera.project(sim.target.camera_points(se3.inv(oTc)))
    meas = Measurement.from_points(uv, np.ones(4, bool))
    Lc = stage.compute(meas, sim.camera, None).L
    stage.configure('ground_truth', 1.0)
    with pytest.raises(FeatureError):
        stage.compute(meas, sim.camera, None)
    Lg = stage.compute(meas, sim.camera, oTc).L
    stage.configure('desired', 1.0)
    Ld = stage.compute(meas, sim.camera, None).L
    # the translation columns scale with 1/Z: constant 0.8, true 2.5, desired 3.0
    assert np.allclose(Lc[0, 0], -1 / 0.8) and np.allclose(Lg[0, 0], -1 / 2.5)
    assert np.allclose(Ld[0, 0], -1 / 3.0)
    with pytest.raises(ValueError):
        stage.configure('oracle', 1.0)


def test_extraction_stage_flags_a_dot_leaving_the_image():
    params = load_scenario(CONFIG)
    sim, extract, _, _ = build_stages(params)
    extract.process(sim.render())
    # slide the camera sideways until the target's left dots leave the image
    for _ in range(40):
        sim.step(np.array([-0.05, 0, 0, 0, 0, 0]), 1.0)
        meas = extract.process(sim.render())
    uv, valid = meas.points(4)
    truth = sim.camera.project(sim.target.camera_points(se3.inv(sim.pose)))
    inside = sim.camera.in_image(truth, margin=6)
    assert not valid.all()
    assert np.all(valid <= inside)            # nothing reported valid outside the image
    assert np.all(np.isnan(uv[~valid]))


def test_measurement_validation():
    with pytest.raises(ValueError):
        Measurement(('a',), np.zeros(2), np.zeros(2))
    m = Measurement.from_points(np.zeros((2, 2)), np.array([True, False]))
    assert not m.valid
    with pytest.raises(ValueError):
        m.points(3)
    assert isinstance(ExtractionStage, type)


def test_jplus_bank_law_converges_at_a_180_degree_roll_in_geometry():
    """Our J⊕ bank chosen by ‖e‖ (docs/REPRODUCTION.md); a single J⊕ does not."""
    params = load_scenario(CONFIG)
    params['sim_robot']['initial_pose'][5] = np.pi
    params['controller']['law'] = 'jplus_bank'
    params['controller']['jplus.samples'] = 300
    res = run(params, max_iterations=600, measurement='geometry')
    assert res.converged, res.summary()
    params['controller']['law'] = 'jplus'
    single = run(params, max_iterations=600, measurement='geometry')
    assert not single.converged


def test_jplus_bank_with_other_features_commands_zero():
    stage = ServoStage(law='jplus_bank')
    d = _sample()
    stage.set_desired(d)
    out = stage.step(FeatureSample(d.labels, d.s + 0.1, d.L))
    assert np.all(out.twist == 0) and 'bank' in out.reason
    stage.set_learned_bank([np.ones((6, 8)), 2 * np.ones((6, 8))], [0.5, 0.1],
                           labels=tuple(f'x{i}' for i in range(8)))
    out = stage.step(FeatureSample(d.labels, d.s + 0.1, d.L))
    assert np.all(out.twist == 0) and 'does not match' in out.reason
    with pytest.raises(ValueError):
        stage.set_learned_bank([np.ones((6, 8))], [0.5, 0.1])


def test_active_law_names_the_bank_entry_in_charge_and_follows_a_law_change():
    stage = ServoStage(law='current')
    assert stage.active_law == 'current'
    d = _sample()
    stage.set_desired(d)
    k = d.s.size
    stage.configure(law='jplus_bank')
    stage.set_learned_bank([np.eye(6, k), 2 * np.eye(6, k)], [1.0, 0.01], labels=d.labels)
    near = stage.step(FeatureSample(d.labels, d.s + 1e-3, d.L))
    assert near.twist.any() and stage.active_law == 'jplus_bank |e|<=0.01'
    far = stage.step(FeatureSample(d.labels, d.s + 0.1, d.L))
    assert far.twist.any() and stage.active_law == 'jplus_bank |e|<=1'
    # far beyond the largest scale: the largest entry still answers
    stage.step(FeatureSample(d.labels, d.s + 10.0, d.L))
    assert stage.active_law == 'jplus_bank |e|<=1'
    stage.configure(law='mean')
    assert stage.active_law == 'mean'


def test_desired_depth_scale_scales_the_depths():
    params = scenario_parameters({})
    sim = SimulationStage.from_params(params['sim_robot'])
    stage = ControlFeatureStage('point_xy', sim.target, 'desired', 1.0)
    stage.configure('desired', 1.0, 0.0, 0.5)
    stage.desired(se3.pose_from_tu([0, 0, 3.0], [0, 0, 0]))
    oTc = se3.inv(se3.pose_from_tu([0, 0, 2.5], [0, 0, 0]))
    uv = sim.camera.project(sim.target.camera_points(se3.inv(oTc)))
    L = stage.compute(Measurement.from_points(uv, np.ones(4, bool)), sim.camera, None).L
    assert np.allclose(L[0, 0], -1 / (0.5 * 3.0))
    with pytest.raises(ValueError):
        stage.configure('desired', 1.0, 0.0, 0.0)


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), turns=st.integers(-3, 3))
def test_servo_stage_wraps_angular_errors_as_np_mod_does(seed, turns):
    """The step wraps the error of the angular components to (−π, π] (digest §6.3)."""
    rng = np.random.default_rng(seed)
    k = 8
    angular = np.zeros(k, dtype=bool)
    angular[1::2] = True                          # every other component is an angle
    L = rng.normal(size=(k, 6))
    s_star = rng.uniform(-np.pi, np.pi, k)
    stage = ServoStage(law='current', lam=0.5)
    stage.set_desired(FeatureSample(tuple(f'c{i}' for i in range(k)), s_star, L, angular))
    s = s_star + rng.uniform(-3.0, 3.0, k)
    s_turned = s.copy()
    s_turned[angular] += 2.0 * np.pi * turns       # the same angles, other turns
    a = stage.step(FeatureSample(stage.desired.labels, s, L))
    b = stage.step(FeatureSample(stage.desired.labels, s_turned, L))
    e = s_turned - s_star
    e[angular] = np.mod(e[angular] + np.pi, 2.0 * np.pi) - np.pi
    assert np.all(np.abs(e[angular]) <= np.pi)
    ref = ServoStage(law='current', lam=0.5)       # no angular mask: the wrapped error given
    ref.set_desired(FeatureSample(stage.desired.labels, np.zeros(k), L))
    c = ref.step(FeatureSample(stage.desired.labels, e, L))
    assert np.array_equal(b.twist, c.twist)        # bit for bit np.mod's wrap
    np.testing.assert_allclose(a.twist, b.twist, rtol=0, atol=1e-12)
