"""Tag targets: L against finite differences, image path = geometry path, partial boards, loops."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.control.status import ServoStatus
from vs_ros.core.features.base import FeatureError
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.geometry import se3
from vs_ros.core.kinds import kind_of_type, KINDS, make_family, make_target
from vs_ros.core.kinds.tags import BOARD, TAG_FAMILIES, TAG_POSE_FAMILIES
from vs_ros.core.loop.scenario import run
from vs_ros.core.params import ParameterError
from vs_ros.core.scenarios.schema import load_parameter_file, scenario_parameters
from vs_ros.core.scenarios.typed import ExtractionConfig
from vs_ros.core.sim.render import Renderer
from vs_ros.core.stages.control_features import ControlFeatureStage, FeatureSample
from vs_ros.core.stages.servo import ServoStage
from vs_ros.core.vision.measurement import Measurement

TAG = {'target.type': 'tag', 'target.tag_dictionary': 'apriltag_36h11', 'target.tag_id': 4,
       'target.tag_side': 0.2, 'target.tag_margin': 1, 'target.tags': list(BOARD)}
BOARD_P = dict(TAG, **{'target.type': 'tag_board'})
DESIRED = se3.pose_from_tu([0.0, 0.0, 1.0], [0, 0, 0])
SETTINGS = {'tags.refine': 'edges', 'tags.adaptive_win': [3, 23, 10],
            'tags.min_perimeter_rate': 0.03, 'tags.max_perimeter_rate': 4.0,
            'tags.error_correction_rate': 0.6, 'tags.edge_window': 0.0,
            'tags.min_marker_distance_rate': -1.0}
CAMERAS = {
    'perspective': {'model': 'perspective', 'fu': 500.0, 'width': 640, 'height': 480},
    'unified': {'model': 'unified', 'fu': 400.0, 'xi': 0.8, 'width': 640, 'height': 480},
    'fisheye': {'model': 'equidistant', 'fu': 250.0, 'width': 640, 'height': 480},
}


def _pose(rng, roll=np.pi, tilt=0.35, depth=(0.8, 1.4)):
    tu = rng.uniform(-tilt, tilt, 3)
    tu[2] = rng.uniform(-roll, roll)
    return se3.pose_from_tu([*rng.uniform(-0.08, 0.08, 2), rng.uniform(*depth)], tu)


def test_the_kind_is_registered():
    """Both target types are the ``tags`` kind, with its extractor and families."""
    assert KINDS['tags'].types == ('tag', 'tag_board')
    assert kind_of_type('tag_board').extractor == 'tags'
    assert set(KINDS['tags'].families) == set(TAG_FAMILIES) | set(TAG_POSE_FAMILIES)
    t = make_target(TAG)
    assert t.kind == 'tags' and t.n_points == 4
    assert np.allclose(t.points_o, [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0],
                                    [-0.1, 0.1, 0]])
    b = make_target(BOARD_P)
    assert b.n_points == 16 and b.scene_object.ids == (0, 1, 2, 3)


@pytest.mark.parametrize('bad, match', [
    ({'target.tags': [0, 0, 0, 0.1]}, '5 finite values'),
    ({'target.tags': [0.5, 0, 0, 0.1, 0]}, 'integers'),
    ({'target.tags': [0, 0, 0, 0.1, 0, 1, 0.05, 0, 0.1, 0]}, 'overlap'),
    ({'target.tags': [0, 0, 0, 0.1, 0, 0, 0.5, 0, 0.1, 0]}, 'distinct'),
    ({'target.tags': [900, 0, 0, 0.1, 0]}, 'tag id'),
])
def test_bad_boards_are_parameter_errors(bad, match):
    """A malformed board is a ParameterError naming the problem."""
    with pytest.raises(ParameterError, match=match):
        make_target(dict(BOARD_P, **bad))


@pytest.mark.parametrize('name', TAG_FAMILIES)
@pytest.mark.parametrize('kind', ['tag', 'tag_board'])
def test_L_is_the_rate_of_s(name, kind):
    """L from ground truth equals finite differences of s under a small camera twist."""
    target = make_target(dict(TAG, **{'target.type': kind}))
    fam = make_family(name, target, depth_source='ground_truth')
    fam.set_desired(DESIRED)
    rng = np.random.default_rng(3)
    for _ in range(10):
        cTo = _pose(rng)
        s, L = fam.compute_truth(cTo)
        num = numeric_interaction_matrix(lambda oTc: fam.from_truth(se3.inv(oTc)),
                                         se3.inv(cTo), difference=_wrap(fam))
        assert np.allclose(L, num, rtol=1e-5, atol=1e-6), name


def _wrap(fam):
    mask = fam.feature.angular()

    def diff(a, b):
        d = a - b
        d[mask] = np.mod(d[mask] + np.pi, 2 * np.pi) - np.pi
        return d
    return diff


@pytest.mark.parametrize('cam_name', sorted(CAMERAS))
def test_image_path_equals_geometry(cam_name):
    """Rendered tag → extraction → s equals the geometric s (lifting through each model)."""
    cam = make_camera(CAMERAS[cam_name])
    target = make_target(TAG)
    name = 'tag_point_xy' if cam_name == 'perspective' else 'tag_point_sphere'
    stage = ControlFeatureStage(name, target)
    stage.desired(DESIRED)
    extract = KINDS['tags'].make_extraction(ExtractionConfig.from_params(SETTINGS), target, cam,
                                            DESIRED)
    r = Renderer(cam, target.scene_object, supersample=4, background=30)
    rng = np.random.default_rng(11)
    done = 0
    while done < 3:
        cTo = _pose(rng, tilt=0.3, depth=(0.9, 1.2))
        oTc = se3.inv(cTo)
        if not r.ground_truth(oTc)[0].visible.all():
            continue
        meas = extract.process(r.render(oTc))
        got = stage.compute(meas, cam, oTc)
        want = stage.compute_truth(oTc)
        assert got.labels == want.labels
        # 0.05 px corner error ≈ 1e-4 rad (f = 250–500 px)
        assert np.abs(_wrap(stage.family)(got.s, want.s)).max() < 3e-4, cam_name
        done += 1


def test_lost_tag_and_lost_measurement():
    """A lone tag is whole or lost; the all-lost measurement has 4 NaN corners per tag."""
    target = make_target(TAG)
    cam = make_camera(CAMERAS['perspective'])
    fam = make_family('tag_point_xy', target)
    fam.set_desired(DESIRED)
    lost = KINDS['tags'].lost_measurement(target)
    assert lost.labels == tuple(f'p{i}.{c}' for i in range(4) for c in 'uv')
    assert np.isnan(lost.values).all() and not lost.valid
    with pytest.raises(FeatureError, match='tag 4 lost'):
        fam.compute_labelled(lost, cam, DESIRED)
    board = make_target(BOARD_P)
    bf = make_family('tag_point_xy', board)
    bf.set_desired(DESIRED)
    with pytest.raises(FeatureError, match='every tag'):
        bf.compute_labelled(KINDS['tags'].lost_measurement(board), cam, DESIRED)


@settings(max_examples=25, deadline=None)
@given(hidden=st.sets(st.integers(0, 3), max_size=3), seed=st.integers(0, 1000),
       name=st.sampled_from(TAG_FAMILIES))
def test_partial_board_rows_are_the_full_rows(hidden, seed, name):
    """Hidden tags drop their rows; the visible rows equal those of the full set (separable)."""
    cam = make_camera(CAMERAS['perspective'])
    board = make_target(BOARD_P)
    fam = make_family(name, board, depth_source='ground_truth')
    fam.set_desired(DESIRED)
    cTo = _pose(np.random.default_rng(seed), tilt=0.2)
    uv = cam.project(board.camera_points(cTo))
    valid = np.ones(16, bool)
    for k in hidden:
        valid[4 * k:4 * k + 4] = False
    meas = Measurement.from_points(uv, valid)
    full = make_family(name, board)
    full.set_desired(DESIRED)
    all_labels, s_all, L_all = full.compute_labelled(Measurement.from_points(uv, np.ones(16,
                                                                                         bool)),
                                                     cam, cTo)
    labels, s, L = fam.compute_labelled(meas, cam, cTo)
    rows = [all_labels.index(lbl) for lbl in labels]
    assert len(labels) == len(all_labels) * (4 - len(hidden)) // 4
    assert np.allclose(s, s_all[rows]) and np.allclose(L, L_all[rows])
    if hidden:
        with pytest.raises(FeatureError):
            fam.compute(meas, cam, cTo)        # the full-set API refuses a partial set


def _servo_sample(n_tags_visible, law='current', partial=True, dof=(0, 1, 2, 3, 4, 5)):
    cam = make_camera(CAMERAS['perspective'])
    board = make_target(BOARD_P)
    st_ = ControlFeatureStage('tag_point_xy', board)
    servo = ServoStage(law=law, partial=partial, dof=dof)
    servo.set_desired(st_.desired(DESIRED))
    cTo = se3.pose_from_tu([0.05, -0.02, 1.2], [0.1, -0.05, 0.4])
    uv = cam.project(board.camera_points(cTo))
    valid = np.zeros(16, bool)
    valid[:4 * n_tags_visible] = True
    sample = st_.compute(Measurement.from_points(uv, valid), cam, se3.inv(cTo))
    full = st_.compute(Measurement.from_points(uv, np.ones(16, bool)), cam, se3.inv(cTo))
    return servo, sample, full


@pytest.mark.parametrize('law', ['current', 'desired', 'mean', 'blend'])
def test_servo_uses_the_matching_rows(law):
    """A subset's twist is the law applied to the matching rows of s* and L*."""
    servo, sample, full = _servo_sample(2, law)
    out = servo.step(sample)
    assert out.status is ServoStatus.RUNNING and 'on 16 of 32 features' in out.reason
    d = servo.desired
    rows = [d.labels.index(lbl) for lbl in sample.labels]
    e = sample.s - d.s[rows]
    Lhat = {'current': sample.L, 'desired': d.L[rows], 'mean': 0.5 * (sample.L + d.L[rows]),
            'blend': 0.5 * sample.L + 0.5 * d.L[rows]}[law]
    assert np.allclose(out.twist, -0.2 * np.linalg.pinv(Lhat) @ e)
    # every tag seen: the ordinary path, same as without the option
    ref = ServoStage(law=law)
    ref.set_desired(d)
    assert np.allclose(servo.step(full).twist, ref.step(full).twist)


def test_servo_rank_and_option_checks():
    """One tag (4 points) keeps rank 6; without the option or for J⊕-like laws: zero twist."""
    servo, one, _ = _servo_sample(1)
    assert servo.step(one).rank == 6
    servo, one, _ = _servo_sample(1, partial=False)
    out = servo.step(one)
    assert out.status is ServoStatus.FEATURES_LOST and not out.twist.any()
    servo, one, _ = _servo_sample(1, law='partitioned')
    out = servo.step(one)
    assert out.status is ServoStatus.FEATURES_LOST and 'needs every feature' in out.reason
    # a degenerate subset: two corners of one tag (4 rows < 6 DOF)
    servo, one, _ = _servo_sample(1)
    two = FeatureSample(one.labels[:4], one.s[:4], one.L[:4])
    out = servo.step(two)
    assert out.status is ServoStatus.FEATURES_LOST and 'rank' in out.reason
    assert not out.twist.any()
    # but with 3 DOF controlled, 4 rows may be enough
    servo, one, _ = _servo_sample(1, dof=(0, 1, 5))
    out = servo.step(FeatureSample(one.labels[:4], one.s[:4], one.L[:4]))
    assert out.status is ServoStatus.RUNNING and out.twist[[2, 3, 4]].tolist() == [0, 0, 0]
    # a label that is not desired, repeated labels, NaN
    bad = FeatureSample(('x0', 'zz'), np.zeros(2), np.zeros((2, 6)))
    assert 'not one of' in servo.step(bad).reason
    rep = FeatureSample(('x0', 'x0'), np.zeros(2), np.zeros((2, 6)))
    assert 'repeated' in servo.step(rep).reason
    nan = FeatureSample(one.labels, np.full_like(one.s, np.nan), one.L)
    assert servo.step(nan).status is ServoStatus.FEATURES_LOST


def _scenario(path, **over):
    sec = load_parameter_file(path)
    for key, value in over.items():
        node, name = key.split(':')
        sec.setdefault(node, {})[name] = value
    return scenario_parameters(sec)


@pytest.mark.parametrize('roll, law', [(np.pi / 4, 'current'), (np.pi, 'partitioned')])
def test_apriltag_converges_in_the_core(roll, law):
    """config/apriltag.yaml: from its 45° roll, and from 180° with the partitioned law."""
    p = _scenario('config/apriltag.yaml',
                  **{'sim_robot:initial_pose': [0.0, 0.0, 0.6, 0.0, 0.0, roll],
                     'controller:law': law})
    res = run(p, max_iterations=200)
    assert res.converged, res.summary()
    assert res.translation_error < 5e-3 and res.rotation_error < np.radians(0.5), res.summary()


def test_board_converges_with_a_tag_hidden_at_the_start():
    """config/apriltag_board.yaml: tag 1 starts outside the image; the servo still converges."""
    p = _scenario('config/apriltag_board.yaml')
    from vs_ros.core.loop.scenario import build_stages
    stages = build_stages(p)
    sim, extract = stages[0], stages[1]
    first = extract.process(sim.render())
    assert not first.valid and np.isfinite(first.values).sum() >= 8     # some tags, not all
    res = run(p, max_iterations=250)
    assert res.converged, res.summary()
