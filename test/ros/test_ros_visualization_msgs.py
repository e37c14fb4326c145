"""Marker, Path and overlay message conversions (no DDS): decoded content equals the model."""

import numpy as np
import pytest

from vs_ros.core.geometry.se3 import pose_from_tu
from vs_ros.core.kinds import make_target
from vs_ros.core.kinds import target_markers
from vs_ros.core.scenarios.schema import node_schema
from vs_ros.core.sim.markers import MarkerSpec


def test_marker_array_decodes_to_the_target_model():
    from visualization_msgs.msg import Marker
    from vs_ros.ros.conversions import msg_to_pose
    from vs_ros.ros.markers import specs_to_array
    t = make_target(node_schema('sim_robot').resolve({'target.type': 'cc_sphere',
                                                      'target.radius': 0.2}))
    arr = specs_to_array(target_markers(t), 'world', clear=True)
    assert arr.markers[0].action == Marker.DELETEALL
    body, marks = arr.markers[1:]
    assert body.type == Marker.SPHERE and body.header.frame_id == 'world'
    np.testing.assert_allclose(msg_to_pose(body.pose)[:3, 3], t.scene_object.sphere.center_o)
    assert body.scale.x == pytest.approx(0.4)
    assert marks.type == Marker.SPHERE_LIST
    np.testing.assert_allclose([[p.x, p.y, p.z] for p in marks.points], t.scene_object.marks_o)


def test_marker_pose_and_per_point_colours_survive_the_conversion():
    from vs_ros.ros.conversions import msg_to_pose
    from vs_ros.ros.markers import spec_to_marker
    T = pose_from_tu(np.array([0.1, -0.2, 0.3]), np.array([0.4, 0.1, -0.7]))
    spec = MarkerSpec('SPHERE_LIST', 'x', 3, T, (0.1, 0.1, 0.1), (1, 0, 0, 1),
                      [[0, 0, 0], [1, 2, 3]], [[1, 0, 0, 1], [0, 1, 0, 0.5]])
    m = spec_to_marker(spec, 'world')
    np.testing.assert_allclose(msg_to_pose(m.pose), T, atol=1e-12)
    assert (m.ns, m.id, len(m.colors)) == ('x', 3, 2) and m.colors[1].a == pytest.approx(0.5)
    with pytest.raises(ValueError):
        MarkerSpec('SPHERE_LIST', 'x', 0, T, points=[[0, 0, np.nan]])
    with pytest.raises(ValueError):
        MarkerSpec('SPHERE_LIST', 'x', 0, T, points=[[0, 0, 0]], colours=[[1, 1, 1, 1]] * 2)


def test_camera_path_keeps_the_newest_poses_one_per_frame():
    from vs_ros.ros.conversions import pose_to_msg
    from vs_ros.ros.markers import CameraPath, path_positions
    path = CameraPath('world', 3)
    for k in range(5):
        p = pose_to_msg(pose_from_tu(np.array([k, 0.0, 0.0]), np.zeros(3)))
        p.header.stamp.sec = k
        path.append(p)
        assert len(path.msg().poses) == min(k + 1, 3)
    msg = path.msg()
    np.testing.assert_allclose(path_positions(msg)[:, 0], [2, 3, 4])
    assert msg.header.stamp.sec == 4 and msg.header.frame_id == 'world'
    path.resize(2)
    np.testing.assert_allclose(path_positions(path.msg())[:, 0], [3, 4])


def test_camera_path_records_motion_not_frames():
    """A converged camera (the same pose frame after frame) adds nothing; a small move does."""
    from vs_ros.ros.conversions import pose_to_msg
    from vs_ros.ros.markers import CameraPath, pose_step
    path = CameraPath('world', 1000, min_step=1e-4)
    base = pose_from_tu(np.array([0.0, 0.0, 3.0]), np.array([0.0, 0.0, 0.3]))
    for _ in range(50):
        path.append(pose_to_msg(base))
    assert len(path.poses) == 1
    nudge = pose_from_tu(np.array([0.0, 0.0, 3.0 + 5e-5]), np.array([0.0, 0.0, 0.3]))
    assert not path.append(pose_to_msg(nudge))         # below the step: still one pose
    assert path.append(pose_to_msg(pose_from_tu(np.array([0.0, 0.0, 3.001]),
                                                np.array([0.0, 0.0, 0.3]))))
    turned = pose_from_tu(np.array([0.0, 0.0, 3.001]), np.array([0.0, 0.0, 0.3 + 1e-3]))
    d, angle = pose_step(path.poses[-1].pose, pose_to_msg(turned).pose)
    assert d == pytest.approx(0.0, abs=1e-12) and angle == pytest.approx(1e-3, rel=1e-6)
    assert path.append(pose_to_msg(turned)) and len(path.poses) == 3    # a pure rotation too
    every = CameraPath('world', 10)                    # min_step 0: one pose per frame
    for _ in range(4):
        every.append(pose_to_msg(base))
    assert len(every.poses) == 4


def test_colour_images_are_drawn_in_colour():
    from vs_ros.ros.overlay import colour_view
    a = np.zeros((2, 2, 4), np.uint8)
    a[..., 0], a[..., 2] = 10, 30
    assert colour_view(a, 'bgra8')[0, 0].tolist() == [30, 0, 10]
    assert colour_view(a, 'rgba8')[0, 0].tolist() == [10, 0, 30]
    assert colour_view(a[..., :3], 'BGR8')[0, 0].tolist() == [30, 0, 10]
    assert colour_view(np.zeros((2, 2), np.uint8), 'mono8') is None
    assert colour_view(np.zeros((2, 2, 3), np.uint16), 'rgb8') is None
