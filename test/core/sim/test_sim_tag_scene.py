"""Tag boards as scene objects: geometry, validation, and the ray-cast bitmap."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.geometry.se3 import inv, pose_from_tu
from vs_ros.core.sim.render import Renderer
from vs_ros.core.sim.tag_scene import TagBoard, TagSpec
from vs_ros.core.sim.textures import TexturedSquares
from vs_ros.core.vision.tags import tag_bitmap

CAM = PerspectiveCamera(Intrinsics(400.0, 400.0, 159.5, 119.5, 320, 240))


@settings(max_examples=30, deadline=None)
@given(x=st.floats(-1, 1), y=st.floats(-1, 1), side=st.floats(0.01, 1), a=st.floats(-4, 4))
def test_tag_corners_are_a_square_in_opencv_order(x, y, side, a):
    """Corners TL, TR, BR, BL: a square of side s, clockwise seen from −z (the camera)."""
    c = TagSpec(1, x, y, side, a).corners()
    e = np.roll(c, -1, axis=0) - c
    assert np.allclose(np.linalg.norm(e, axis=1), side)
    assert np.allclose(np.einsum('ij,ij->i', e, np.roll(e, -1, axis=0)), 0, atol=1e-12)
    assert np.allclose(c.mean(axis=0), [x, y, 0])
    # image-like orientation: x right, y down; TL→TR along ex = (cos a, sin a)
    assert np.allclose(e[0] / side, [np.cos(a), np.sin(a), 0])
    assert np.cross(e[0], e[1])[2] > 0      # +z: clockwise as seen from the camera side


def test_board_validation():
    """Distinct ids, ids in the dictionary, no overlapping margins, sane grey levels."""
    with pytest.raises(ValueError, match='distinct'):
        TagBoard('apriltag_36h11', [(1, 0, 0, 0.1), (1, 0.5, 0, 0.1)])
    with pytest.raises(ValueError, match='tag id'):
        TagBoard('apriltag_16h5', [(99, 0, 0, 0.1)])
    with pytest.raises(ValueError, match='overlap'):
        TagBoard('apriltag_36h11', [(1, 0, 0, 0.1), (2, 0.12, 0, 0.1)])   # margins 12.5 mm
    TagBoard('apriltag_36h11', [(1, 0, 0, 0.1), (2, 0.126, 0, 0.1)])
    with pytest.raises(ValueError, match='side'):
        TagBoard('apriltag_36h11', [(1, 0, 0, 0.0)])
    with pytest.raises(ValueError, match='at least one'):
        TagBoard('apriltag_36h11', [])
    with pytest.raises(ValueError, match='unknown tag dictionary'):
        TagBoard('nope', [(1, 0, 0, 0.1)])
    with pytest.raises(ValueError, match='black'):
        TagBoard('apriltag_36h11', [(1, 0, 0, 0.1)], black=-3)
    with pytest.raises(ValueError, match='orthonormal'):
        TexturedSquares([[0, 0, 1]], [[1, 0, 0]], [[1, 1, 0]], [0.1], np.zeros((1, 2, 2)))


def test_rendered_cells_are_the_bitmap():
    """Fronto-parallel: 10 px per cell, every cell's centre pixel has the bitmap's grey level."""
    board = TagBoard.single('apriltag_36h11', 17, 0.2, black=20, white=230)
    # 10 cells (8 + 2 margin) of 25 mm; at Z = 1 m, f = 400 → 10 px per cell
    r = Renderer(CAM, board, supersample=2, background=90)
    cTo = pose_from_tu([0.0, 0.0, 1.0], [0, 0, 0])
    img = r.render(inv(cTo)).astype(int)
    bm = tag_bitmap('apriltag_36h11', 17, 1)
    expect = np.where(bm > 0, 230, 20)
    # cell (row i, col j) centre at x = −0.125 + 0.025(j + ½) → u = 159.5 + 400 x
    u = (159.5 + 400 * (-0.125 + 0.025 * (np.arange(10) + 0.5))).round().astype(int)
    v = (119.5 + 400 * (-0.125 + 0.025 * (np.arange(10) + 0.5))).round().astype(int)
    assert np.array_equal(img[np.ix_(v, u)], expect)
    assert img[0, 0] == 90 and img[-1, -1] == 90


def test_back_face_and_visibility():
    """From behind the sheet shows its back grey level and no corner counts as visible."""
    board = TagBoard.single('apriltag_36h11', 2, 0.2, back=128)
    cTo = pose_from_tu([0.0, 0.0, 1.0], [0.0, np.pi, 0.0])      # looking at the back
    r = Renderer(CAM, board, supersample=2, background=0)
    img = r.render(inv(cTo))
    assert img[120, 160] == 128 and set(np.unique(img)) <= {0, 128} | set(range(1, 128))
    gt = r.ground_truth(inv(cTo))[0]
    assert gt.imaged.all() and not gt.visible.any()
    front = r.ground_truth(inv(pose_from_tu([0.0, 0.0, 1.0], [0, 0, 0])))[0]
    assert front.visible.all()
    assert np.allclose(front.uv[0], [159.5 - 40, 119.5 - 40])      # TL corner


@settings(max_examples=8, deadline=None)
@given(rx=st.floats(-0.8, 0.8), ry=st.floats(-0.8, 0.8), rz=st.floats(-3, 3))
def test_oblique_cells_match_the_bitmap(rx, ry, rz):
    """Pixels whose footprint lies inside one cell have exactly that cell's grey level."""
    board = TagBoard.single('apriltag_36h11', 5, 0.2)
    cTo = pose_from_tu([0.0, 0.0, 0.9], [rx, ry, rz])
    r = Renderer(CAM, board, supersample=4, background=77)
    img = r.render(inv(cTo))
    bm = tag_bitmap('apriltag_36h11', 5, 1)
    oTc = inv(cTo)
    # cell centres in the object frame → pixels; test the ones 3 px from any cell line
    jj, ii = np.meshgrid(np.arange(10), np.arange(10))
    P = np.stack([-0.125 + 0.025 * (jj + 0.5), -0.125 + 0.025 * (ii + 0.5),
                  np.zeros_like(jj, float)], axis=-1).reshape(-1, 3)
    cP = P @ cTo[:3, :3].T + cTo[:3, 3]
    uv = CAM.project(cP)
    px = np.rint(uv).astype(int)
    inside = (px[:, 0] >= 0) & (px[:, 0] < 320) & (px[:, 1] >= 0) & (px[:, 1] < 240)
    # the pixel's own ray must land within 0.3 cell of the cell centre
    ray = CAM.lift(px.astype(float))
    n = cTo[:3, 2]
    t = (cTo[:3, 3] @ n) / (ray @ n)
    X = (t[:, None] * ray - cTo[:3, 3]) @ cTo[:3, :3]
    near = np.abs(X[:, :2] - P[:, :2]).max(axis=1) < 0.3 * 0.025
    sel = inside & near
    assert oTc.shape == (4, 4)
    got = img[px[sel, 1], px[sel, 0]]
    want = bm.reshape(-1)[sel]
    assert np.array_equal(got, want)
