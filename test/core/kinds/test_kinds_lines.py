"""Line targets through the pipeline: L = d s / d twist, image = geometry, lost lines, loop."""

from pathlib import Path

import numpy as np
import pytest

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.features.base import FeatureError, wrap_angle
from vs_ros.core.features.finite_difference import numeric_interaction_matrix
from vs_ros.core.geometry import se3
from vs_ros.core.kinds import make_family, make_target
from vs_ros.core.kinds.lines import LINE_FAMILIES
from vs_ros.core.kinds.lines.extraction import line_labels, LineExtractionStage
from vs_ros.core.kinds.lines.families import constant_depth_line
from vs_ros.core.loop.scenario import run
from vs_ros.core.params import ParameterError
from vs_ros.core.scenarios.schema import load_scenario, node_schema
from vs_ros.core.sim.render import Renderer
from vs_ros.core.sim.scene import Scene
from vs_ros.core.stages.control_features import ControlFeatureStage
from vs_ros.core.stages.extraction import lost_measurement, make_extraction

ROOT = Path(__file__).resolve().parents[3]
CAMERAS = {
    'perspective': {'model': 'perspective', 'fu': 500.0, 'width': 640, 'height': 480},
    'unified': {'model': 'unified', 'fu': 300.0, 'xi': 0.8, 'width': 640, 'height': 480},
}
DESIRED = se3.pose_from_tu([0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
#: an initial view: rolled 17°, tilted, off-centre
VIEW = se3.pose_from_tu([0.05, -0.03, 1.2], [0.1, -0.1, 0.3])


def _params(**over):
    return node_schema('feature_extractor').resolve({'target.type': 'lines', **over})


def _wrap_diff(family):
    mask = family.feature.angular()

    def diff(a, b):
        d = a - b
        d[mask] = wrap_angle(d[mask])
        return d
    return diff


def _pose(rng):
    return se3.pose_from_tu([*rng.uniform(-0.1, 0.1, 2), rng.uniform(0.8, 1.5)],
                            rng.uniform(-0.4, 0.4, 3))


@pytest.mark.parametrize('name', LINE_FAMILIES)
def test_line_families_L_is_the_rate_of_s_with_ground_truth_lines(name):
    fam = make_family(name, make_target(_params()))
    fam.set_desired(DESIRED)
    rng = np.random.default_rng(5)
    for _ in range(20):
        cTo = _pose(rng)
        s, L = fam.compute_truth(cTo)
        num = numeric_interaction_matrix(lambda oTc: fam.from_truth(se3.inv(oTc)),
                                         se3.inv(cTo), difference=_wrap_diff(fam))
        scale = max(1.0, np.abs(L).max())
        assert np.allclose(L, num, atol=1e-5 * scale), name


@pytest.mark.parametrize('source', ['constant', 'desired'])
def test_estimated_lines_change_only_the_translation_columns(source):
    """The rotation block of L needs no 3D estimate; constant/desired are exact at s*."""
    target = make_target(_params())
    fam = make_family('line_spherical', target, depth_source=source, depth_constant=1.0)
    s_star, L_star = fam.set_desired(DESIRED)
    s, L = fam.compute_truth(DESIRED)
    # the rectangle lies in Z = 1 at the desired pose: both estimates are then the truth
    assert np.allclose(L, L_star, atol=1e-12)
    num = numeric_interaction_matrix(lambda oTc: fam.from_truth(se3.inv(oTc)), se3.inv(VIEW),
                                     difference=_wrap_diff(fam))
    _, L = fam.compute_truth(VIEW)
    assert np.allclose(L[:, 3:], num[:, 3:], atol=1e-6)
    assert not np.allclose(L[:, :3], num[:, :3], atol=1e-3)   # an estimate, not the truth


def test_constant_depth_line_lies_in_the_interpretation_plane_at_that_depth():
    n1 = np.array([0.3, -0.8, 0.2])
    n1 /= np.linalg.norm(n1)
    P = constant_depth_line(n1, 0.7)
    assert np.allclose(P @ n1, 0.0) and np.allclose(P[:, 2], 0.7)
    # its foot is the point of the line closest to the centre
    u = P[1] - P[0]
    assert abs(P[0] @ u) < 1e-12


@pytest.mark.parametrize('cam_name', list(CAMERAS))
@pytest.mark.parametrize('name', ['line_spherical', 'line_spherical_cartesian',
                                  'line_rho_theta'])
def test_line_features_from_the_rendered_image_equal_the_geometry(cam_name, name):
    cam = make_camera(CAMERAS[cam_name])
    target = make_target(_params())
    fam = make_family(name, target)
    if name == 'line_rho_theta' and cam_name != 'perspective':
        with pytest.raises(FeatureError, match='perspective'):
            fam.check_camera(cam)
        return
    fam.set_desired(DESIRED)
    stage = make_extraction(_params(), target, cam, DESIRED)
    img = Renderer(cam, target.scene_object, supersample=8).render(se3.inv(VIEW))
    meas = stage.process(img)
    assert meas.valid and meas.labels == line_labels(4)
    s_img, L_img = fam.compute(meas, cam, VIEW)
    s_geo, L_geo = fam.compute_truth(VIEW)
    d = _wrap_diff(fam)(s_img, s_geo)
    # perspective: 0.3 px over 640 px; the unified image is 3× smaller
    assert np.abs(d).max() < (5e-4 if cam_name == 'perspective' else 2e-3), d
    assert np.allclose(L_img, L_geo, atol=1e-2 * np.abs(L_geo).max())


def test_identities_follow_a_motion_and_a_jump_beyond_the_gate_is_lost():
    cam = make_camera(CAMERAS['perspective'])
    target = make_target(_params())
    fam = make_family('line_spherical', target)
    fam.set_desired(DESIRED)
    stage = make_extraction(_params(), target, cam, DESIRED)
    render = Renderer(cam, target.scene_object).render
    # a 150° roll in small steps: nearest-to-desired would swap the lines, tracking does not
    for roll in np.linspace(0.0, np.deg2rad(150), 16):
        cTo = se3.pose_from_tu([0.0, 0.0, 1.0], [0.0, 0.0, roll])
        s, _ = fam.compute(stage.process(render(se3.inv(cTo))), cam, cTo)
        assert np.abs(_wrap_diff(fam)(s, fam.from_truth(cTo))).max() < 5e-4
    far = se3.pose_from_tu([0.15, 0.0, 1.0], [0.0, 0.0, 0.0])
    meas = stage.process(render(se3.inv(far)))
    assert not meas.valid
    with pytest.raises(FeatureError, match='lost'):
        fam.compute(meas, cam, far)


def test_a_missing_line_is_lost_and_the_others_measured():
    cam = make_camera(CAMERAS['perspective'])
    target = make_target(_params())
    stage = make_extraction(_params(), target, cam, DESIRED)
    # first frame with all four lines fixes the identities; then line 2 disappears
    stage.process(Renderer(cam, target.scene_object).render(se3.inv(DESIRED)))
    three = Scene([o for i, o in enumerate(target.scene_object) if i != 2])
    meas = stage.process(Renderer(cam, three).render(se3.inv(DESIRED)))
    values = meas.values.reshape(4, 4)
    assert np.isnan(values[2]).all() and (meas.quality.reshape(4, 4)[2] == 0).all()
    assert np.isfinite(np.delete(values, 2, axis=0)).all()
    fam = make_family('line_spherical', target)
    fam.set_desired(DESIRED)
    with pytest.raises(FeatureError, match=r'line\(s\) 2 lost'):
        fam.compute(meas, cam, DESIRED)


def test_ambiguous_first_assignment_is_lost_not_guessed():
    """A square frame rolled by 45°: each line is as near two desired lines; none is guessed."""
    square = [0.0, -0.2, 0.0, 1.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 1.0, 0.0,
              0.0, 0.2, 0.0, -1.0, 0.0, 0.0, -0.2, 0.0, 0.0, 0.0, -1.0, 0.0]
    p = _params(**{'target.lines': square})
    cam = make_camera(CAMERAS['perspective'])
    target = make_target(p)
    stage = make_extraction(p, target, cam, DESIRED)
    rolled = se3.pose_from_tu([0.0, 0.0, 1.0], [0.0, 0.0, np.pi / 4])
    meas = stage.process(Renderer(cam, target.scene_object).render(se3.inv(rolled)))
    assert np.isnan(meas.values).all() and not stage.initialised
    # rolled by 10° it is not ambiguous
    small = se3.pose_from_tu([0.0, 0.0, 1.0], [0.0, 0.0, np.deg2rad(10)])
    assert stage.process(Renderer(cam, target.scene_object).render(se3.inv(small))).valid


def test_merged_lines_are_not_one_line():
    """Two drawn segments that cross make one thick component: both lines are lost."""
    cross = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
             0.0, 0.25, 0.0, 1.0, 0.0, 0.0]
    p = _params(**{'target.lines': cross})
    cam = make_camera(CAMERAS['perspective'])
    target = make_target(p)
    stage = make_extraction(p, target, cam, DESIRED)
    meas = stage.process(Renderer(cam, target.scene_object).render(se3.inv(DESIRED)))
    values = meas.values.reshape(3, 4)
    assert np.isnan(values[:2]).all() and np.isfinite(values[2]).all()


def test_lost_measurement_and_bad_parameters():
    target = make_target(_params())
    lost = lost_measurement(target)
    assert lost.labels == line_labels(4) and np.isnan(lost.values).all()
    assert not lost.quality.any()
    with pytest.raises(ParameterError, match='6 finite values per line'):
        make_target(_params(**{'target.lines': [0.0, 0.0, 0.0, 1.0, 0.0]}))
    with pytest.raises(ParameterError, match='direction_o'):
        make_target(_params(**{'target.lines': [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}))
    with pytest.raises(ValueError, match='needs a lines target'):
        make_family('line_spherical', make_target({**_params(), 'target.type': 'square'}))
    with pytest.raises(ValueError, match='does not image every target line'):
        make_extraction(_params(), target, make_camera(CAMERAS['perspective']),
                        se3.pose_from_tu([0.0, 0.0, -1.0], [0.0, 0.0, 0.0]))
    with pytest.raises(ValueError, match='max_width_ratio'):
        LineExtractionStage(None, np.zeros((1, 2, 2)), np.ones((1, 3)), max_width_ratio=0.0)


def test_angular_components_are_flagged():
    target = make_target(_params())
    assert ControlFeatureStage('line_spherical', target).desired(DESIRED).angular.all()
    mask = ControlFeatureStage('line_rho_theta', target).desired(DESIRED).angular
    assert mask.tolist() == [False, True] * 4


def test_lines_config_converges_in_the_core_loop():
    params = load_scenario(ROOT / 'config' / 'lines_spherical.yaml')
    res = run(params, max_iterations=300)
    assert res.converged, res.summary()
    assert res.translation_error < 1e-3 and np.rad2deg(res.rotation_error) < 0.1


def test_edges_refinement_keeps_the_features():
    """
    With lines.refine='edges' the rendered lines give the geometry's features (perspective).

    Within 2.5e-3 where the blobs' fit gives 5e-4: on these clean renders the
    ridge points move the lines by up to 0.1 px (their RMS 0.15 px); the edge
    fit is for real frames (clutter, occluders), docs/EDGE_FITS.md.
    """
    cam = make_camera(CAMERAS['perspective'])
    target = make_target(_params())
    fam = make_family('line_spherical', target)
    fam.set_desired(DESIRED)
    stage = make_extraction(_params(**{'lines.refine': 'edges'}), target, cam, DESIRED)
    assert stage.refine == 'edges'
    img = Renderer(cam, target.scene_object, supersample=8).render(se3.inv(VIEW))
    meas = stage.process(img)
    assert meas.valid and stage.refined.all()
    s_img, _ = fam.compute(meas, cam, VIEW)
    assert np.abs(_wrap_diff(fam)(s_img, fam.from_truth(VIEW))).max() < 2.5e-3
    with pytest.raises(ValueError, match='perspective'):
        make_extraction(_params(**{'lines.refine': 'edges'}), target,
                        make_camera(CAMERAS['unified']), DESIRED)
    with pytest.raises(ValueError, match='refine'):
        stage.configure(refine='ransac')
