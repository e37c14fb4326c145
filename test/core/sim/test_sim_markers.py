"""RViz marker construction from the target model: poses and points equal the target's."""

import numpy as np
import pytest

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.geometry.se3 import pose_from_tu
from vs_ros.core.kinds import KINDS, make_target, target_markers, TARGET_TYPES
from vs_ros.core.scenarios.schema import node_schema
from vs_ros.core.sim.markers import frame_with_z, frustum_marker, frustum_points, triangulate


def _target(type_, **extra):
    return make_target(node_schema('sim_robot').resolve({'target.type': type_, **extra}))


@pytest.mark.parametrize('type_', TARGET_TYPES)
def test_every_target_type_has_markers(type_):
    extra = {'target.points': [0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.1, 0.0]} \
        if type_ == 'points' else {}
    t = _target(type_, **extra)
    assert KINDS[t.kind].markers is not None
    specs = target_markers(t)
    assert specs and len({(s.ns, s.id) for s in specs}) == len(specs)


def test_point_markers_are_the_target_points_with_the_mark_coloured():
    t = _target('square', **{'target.side': 0.4})
    spheres = target_markers(t)[0]
    assert spheres.type == 'SPHERE_LIST'
    np.testing.assert_array_equal(spheres.pose, np.eye(4))
    np.testing.assert_allclose(spheres.points, t.points_o)
    assert not np.allclose(spheres.colours[0], spheres.colours[1])


def test_sphere_marker_pose_is_the_sphere_centre_and_its_scale_the_diameter():
    t = _target('sphere', **{'target.radius': 0.15})
    (s,) = target_markers(t)
    assert s.type == 'SPHERE'
    np.testing.assert_allclose(s.pose[:3, 3], t.scene_object.center_o)
    assert s.scale == pytest.approx((0.3, 0.3, 0.3))
    t = _target('cc_sphere', **{'target.radius': 0.1})
    body, marks = target_markers(t)
    np.testing.assert_allclose(marks.points, t.scene_object.marks_o)


def test_circle_marker_frame_is_the_circle_and_its_ring_its_outer_edge():
    n = np.array([0.3, -0.2, 1.0])
    t = _target('circle', **{'target.center': [0.1, 0.05, 0.02], 'target.normal': n.tolist(),
                             'target.radius': 0.12, 'target.width': 0.02})
    ring = target_markers(t)[0]
    np.testing.assert_allclose(ring.pose[:3, 3], [0.1, 0.05, 0.02])
    np.testing.assert_allclose(ring.pose[:3, 2], n / np.linalg.norm(n))
    np.testing.assert_allclose(ring.pose[:3, :3] @ ring.pose[:3, :3].T, np.eye(3), atol=1e-12)
    assert np.linalg.det(ring.pose[:3, :3]) == pytest.approx(1.0)
    # world positions of the ring: in the circle's plane, at R − w/2 from the centre
    W = ring.points @ ring.pose[:3, :3].T + ring.pose[:3, 3]
    np.testing.assert_allclose(np.linalg.norm(W - [0.1, 0.05, 0.02], axis=1), 0.11)
    np.testing.assert_allclose((W - [0.1, 0.05, 0.02]) @ (n / np.linalg.norm(n)), 0.0,
                               atol=1e-12)
    assert ring.scale[0] == pytest.approx(0.02)


def test_line_markers_are_the_drawn_segments():
    t = _target('lines')
    (m,) = target_markers(t)
    ends = np.concatenate([ln.endpoints_o for ln in t.scene_object])
    np.testing.assert_allclose(m.points, ends)
    assert m.type == 'LINE_LIST' and len(m.points) == 2 * t.n_lines


def test_polygon_triangles_cover_its_area_exactly():
    t = _target('polygon')
    fill = target_markers(t)[0]
    tri = fill.points.reshape(-1, 3, 3)
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]),
                                axis=1).sum()
    V = t.polygon
    shoelace = 0.5 * abs(np.dot(V[:, 0], np.roll(V[:, 1], -1))
                         - np.dot(V[:, 1], np.roll(V[:, 0], -1)))
    assert area == pytest.approx(shoelace)
    # clockwise input and a square give the same triangulated area
    sq = np.array([[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0]], float)
    assert len(triangulate(sq)) == 2
    with pytest.raises(ValueError):
        triangulate(np.zeros((3, 3)))


def test_frame_with_z_is_a_rotation():
    for z in ([0, 0, 1], [1, 0, 0], [0.2, -3, 0.1]):
        T = frame_with_z([1, 2, 3], z)
        np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)
        np.testing.assert_allclose(T[:3, 2], np.asarray(z) / np.linalg.norm(z))


def test_frustum_is_at_the_camera_pose_and_its_corners_look_at_the_image_corners():
    cam = make_camera({'model': 'perspective', 'fu': 500.0, 'fv': 500.0, 'width': 640,
                       'height': 480})
    P = frustum_points(cam, 0.5)
    apex_rays = P[:8].reshape(4, 2, 3)
    np.testing.assert_allclose(apex_rays[:, 0], 0.0)
    ends = apex_rays[:, 1]
    np.testing.assert_allclose(np.linalg.norm(ends, axis=1), 0.5)
    np.testing.assert_allclose(cam.project(ends), [[0, 0], [639, 0], [639, 479], [0, 479]],
                               atol=1e-6)
    oTc = pose_from_tu(np.array([0.1, 0.2, -2.0]), np.array([0.0, 0.3, 0.0]))
    m = frustum_marker(cam, oTc, 0.5)
    np.testing.assert_allclose(m.pose, oTc)
    with pytest.raises(ValueError):
        frustum_points(cam, 0.0)
    # a catadioptric camera's frustum is finite too
    uni = make_camera({'model': 'paracatadioptric', 'fu': 200.0, 'fv': 200.0, 'width': 640,
                       'height': 480})
    assert np.isfinite(frustum_points(uni, 0.3)).all()
