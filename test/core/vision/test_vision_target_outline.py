"""The desired-image shapes of each target kind, against the camera's own projection."""

import numpy as np
import pytest

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.geometry.se3 import pose_from_tu
from vs_ros.core.kinds import KINDS, make_target, TARGET_TYPES
from vs_ros.core.kinds import target_shapes
from vs_ros.core.scenarios.schema import node_schema
from vs_ros.core.vision.overlay import DESIRED_COLOUR, draw_overlay
from vs_ros.core.vision.target_outline import circle_samples, sphere_rim

CTO = pose_from_tu(np.array([0.02, -0.01, 1.2]), np.array([0.1, -0.05, 0.3]))


def _target(type_, **extra):
    p = node_schema('feature_extractor').resolve({'target.type': type_, **extra})
    return make_target(p)


def _camera(model='perspective'):
    return make_camera({'model': model, 'fu': 400.0, 'fv': 400.0, 'width': 640,
                        'height': 480})


@pytest.mark.parametrize('kind', [t for t in TARGET_TYPES if t != 'points'])
def test_every_target_kind_has_an_outline_inside_the_image(kind):
    target = _target(kind)
    assert KINDS[target.kind].outline is not None
    sh = target_shapes(target, _camera(), CTO)
    assert not sh.empty
    for c in sh.curves:
        assert np.isfinite(c).all() and np.all((c > 0) & (c < [640, 480]))


def test_points_are_the_camera_projection():
    target = _target('square')
    cam = _camera()
    sh = target_shapes(target, cam, CTO)
    np.testing.assert_allclose(sh.points, cam.project(target.camera_points(CTO)))
    assert sh.point_labels == ('p0', 'p1', 'p2', 'p3')


def test_lines_start_and_end_at_the_projected_segment_ends_and_bend_in_a_fisheye():
    target = _target('lines')
    cam = _camera('equidistant')
    sh = target_shapes(target, cam, CTO)
    ends = target.line_points(CTO)
    for c, P in zip(sh.curves, ends):
        np.testing.assert_allclose(c[[0, -1]], cam.project(P), atol=1e-9)
    # a straight 3D line images as a curve: the middle sample is off the chord
    c = sh.curves[0]
    a, b, m = c[0], c[-1], c[len(c) // 2]
    e, f = b - a, m - a
    d = abs(e[0] * f[1] - e[1] * f[0]) / np.linalg.norm(e)
    assert d > 0.05


def test_sphere_rim_is_the_circle_of_tangency():
    cO, R = np.array([0.1, -0.2, 1.0]), 0.15
    centre, normal, r = sphere_rim(cO, R)
    X = circle_samples(centre, normal, r)
    np.testing.assert_allclose(np.linalg.norm(X - cO, axis=1), R, atol=1e-12)
    np.testing.assert_allclose(np.einsum('ij,ij->i', X - cO, X), 0.0, atol=1e-12)
    assert sphere_rim(cO, 2.0) is None


def test_sphere_outline_matches_the_analytic_perspective_ellipse():
    target = _target('sphere')
    cam = _camera()
    sh = target_shapes(target, cam, CTO)
    truth = target.scene_object.ground_truth(cam, np.linalg.inv(CTO))
    ell = truth.ellipse
    uv = sh.curves[0]
    # every sampled rim pixel lies on the ellipse (x−g)ᵀ M⁻¹ (x−g) = 4, M the moment matrix
    M = np.array([[ell['n20'], ell['n11']], [ell['n11'], ell['n02']]])
    d = uv - ell['center']
    q = np.einsum('ij,jk,ik->i', d, np.linalg.inv(M), d)
    np.testing.assert_allclose(q, 4.0, rtol=1e-6)


def test_outline_of_a_target_out_of_view_is_gaps_not_an_error():
    target = _target('square')
    behind = pose_from_tu(np.array([0.0, 0.0, -1.0]), np.zeros(3))
    sh = target_shapes(target, _camera(), behind)
    assert np.isnan(sh.points).all()
    out = draw_overlay(np.zeros((480, 640), np.uint8), None, desired=sh)
    assert not np.all(out == DESIRED_COLOUR, axis=2).any()
    with pytest.raises(ValueError):
        target_shapes(target, _camera(), np.full((4, 4), np.nan))
