"""Tag detection: OpenCV decoding, corner order, and the project's pixel convention on renders."""

import cv2
from hypothesis import given, Phase, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from vs_ros.core.cameras.base import Intrinsics
from vs_ros.core.cameras.fisheye import FisheyeCamera
from vs_ros.core.cameras.perspective import PerspectiveCamera
from vs_ros.core.cameras.unified import UnifiedCamera
from vs_ros.core.geometry.se3 import inv, pose_from_tu
from vs_ros.core.sim.render import Renderer
from vs_ros.core.sim.tag_scene import TagBoard
from vs_ros.core.vision.tags import (DICTIONARIES, dictionary, tag_bitmap, tag_cells,
                                     TagDetector)

K = Intrinsics(400.0, 400.0, 159.5, 119.5, 320, 240)
CAMERAS = {
    'perspective': PerspectiveCamera(K),
    'unified': UnifiedCamera(Intrinsics(300.0, 300.0, 160.2, 119.6, 320, 240), 0.8),
    'fisheye': FisheyeCamera(Intrinsics(160.0, 160.0, 159.7, 120.4, 320, 240), k=(1.0,)),
}
_RAYS = {}


def _render(cam_name, board, cTo, **kw):
    """Render ``board`` from pose ``cTo``; return the image and the corners' exact pixels."""
    cam = CAMERAS[cam_name]
    rays = _RAYS.get(cam_name)
    r = Renderer(cam, board, background=40, rays=rays, **kw)
    _RAYS[cam_name] = r.rays
    oTc = inv(cTo)
    return r.render(oTc), r.ground_truth(oTc)[0]


def test_dictionary_names():
    """Dictionaries are named in lower case (AprilTag, ArUco), with the DICT_ prefix too."""
    for name in ('apriltag_36h11', 'apriltag_16h5', 'apriltag_25h9', '4x4_50', 'aruco_original'):
        assert name in DICTIONARIES
    assert dictionary('DICT_APRILTAG_36h11').markerSize == 6
    assert tag_cells('apriltag_36h11') == 8 and tag_cells('4x4_50') == 6
    with pytest.raises(ValueError, match='unknown tag dictionary'):
        dictionary('apriltag_99h1')


def test_bitmap_has_border_and_margin():
    """One pixel per cell: white margin, black border, the id's bits inside."""
    bm = tag_bitmap('apriltag_36h11', 5, margin=2)
    assert bm.shape == (12, 12)
    assert (bm[:2] == 255).all() and (bm[:, -2:] == 255).all()
    assert (bm[2, 2:10] == 0).all() and (bm[2:10, 2] == 0).all()
    assert len(set(map(bytes, bm))) > 2                          # bits inside
    with pytest.raises(ValueError, match='tag id'):
        tag_bitmap('apriltag_16h5', 30)


def test_detector_settings_are_validated():
    """Out-of-range detector settings raise ValueError naming them."""
    with pytest.raises(ValueError, match='ids'):
        TagDetector('apriltag_16h5', ids=[40])
    with pytest.raises(ValueError, match='distinct'):
        TagDetector(ids=[1, 1])
    with pytest.raises(ValueError, match='refine'):
        TagDetector(refine='magic')
    with pytest.raises(ValueError, match='adaptive_win'):
        TagDetector(adaptive_win=(1, 3, 1))
    with pytest.raises(ValueError, match='perimeter'):
        TagDetector(min_perimeter_rate=0.5, max_perimeter_rate=0.2)
    with pytest.raises(ValueError, match='2-D'):
        TagDetector().detect(np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(ValueError, match='uint8 or uint16'):
        TagDetector().detect(np.zeros((40, 40), np.float32))


def test_empty_and_flat_images_give_no_tags():
    """No tag: an empty list, not an error."""
    det = TagDetector()
    assert det.detect(np.zeros((60, 80), np.uint8)) == []
    rng = np.random.default_rng(1)
    assert det.detect(rng.integers(0, 255, (120, 160), dtype=np.uint8)) == []


def test_pixel_convention_on_rendered_ground_truth():
    """
    Refined corners equal the renderer's exact projections (pixel centres at integers).

    The renderer's convention is the project's (pixel (row i, col j) centred at
    (u, v) = (j, i)); a ½-px convention slip would show as a 0.5 px bias.  Also
    checks that the AprilTag refinement's +½ px shift is corrected.
    """
    board = TagBoard.single('apriltag_36h11', 3, 0.2)
    cTo = pose_from_tu([0.013, -0.021, 0.8], [0.25, -0.15, 0.6])
    img, gt = _render('perspective', board, cTo, supersample=8)
    for refine, tol in (('edges', 0.08), ('apriltag', 0.35), ('subpix', 0.45)):
        det = TagDetector(refine=refine).detect(img)
        assert [d.id for d in det] == [3]
        err = det[0].corners - gt.uv
        assert np.abs(err).max() < tol, (refine, err)
        assert np.abs(err.mean(axis=0)).max() < min(tol, 0.2), (refine, err.mean(axis=0))


def test_corner_order_follows_the_tag():
    """Corner 0 is the printed top-left: after a 180° roll it is at the image's bottom-right."""
    board = TagBoard.single('apriltag_36h11', 0, 0.2)
    for roll, where in ((0.0, 0), (np.pi, 2)):
        cTo = pose_from_tu([0.0, 0.0, 0.6], [0.0, 0.0, roll])
        img, gt = _render('perspective', board, cTo, supersample=4)
        det = TagDetector().detect(img)
        c = det[0].corners
        assert np.allclose(c, gt.uv, atol=0.1)
        # the corner with the smallest u + v (image top-left) is corner `where`
        assert int(np.argmin(c.sum(axis=1))) == where


def test_ids_filter_and_uint16():
    """Only the wanted ids are kept; mono16 images are detected too."""
    board = TagBoard('apriltag_36h11', [(1, -0.06, 0.0, 0.09), (2, 0.06, 0.0, 0.09)])
    img, _ = _render('perspective', board, pose_from_tu([0.0, 0.0, 0.5], [0.0, 0.0, 0.1]),
                     supersample=4)
    assert [d.id for d in TagDetector().detect(img)] == [1, 2]
    assert [d.id for d in TagDetector(ids=[2]).detect(img)] == [2]
    assert [d.id for d in TagDetector().detect(img.astype(np.uint16) * 257)] == [1, 2]


def test_repeated_id_is_reported_with_its_count():
    """Two copies of one id are both reported, by position, each flagged with the count."""
    bm = cv2.resize(tag_bitmap('apriltag_36h11', 4, 1), (80, 80), interpolation=cv2.INTER_NEAREST)
    img = np.full((120, 240), 128, np.uint8)
    img[20:100, 20:100] = bm
    img[20:100, 140:220] = bm
    det = TagDetector().detect(img)
    assert [d.id for d in det] == [4, 4]
    assert [d.count for d in det] == [2, 2] and all(d.repeated for d in det)
    assert det[0].corners[:, 0].mean() < det[1].corners[:, 0].mean()     # left one first
    assert det[0].to_json()['repeated'] is True and det[0].to_json()['count'] == 2
    img[20:100, 140:220] = 128
    det = TagDetector().detect(img)
    assert [(d.id, d.count, d.repeated) for d in det] == [(4, 1, False)]


def test_nested_outlines_of_one_tag_count_once():
    """A large tag on a dark background: margin, border and both passes give one tag."""
    bm = cv2.resize(tag_bitmap('apriltag_36h11', 7, 1), (200, 200),
                    interpolation=cv2.INTER_NEAREST)
    img = np.full((240, 320), 30, np.uint8)
    img[20:220, 60:260] = bm
    for complete in (True, False):
        det = TagDetector(complete=complete).detect(img)
        assert [(d.id, d.count) for d in det] == [(7, 1)], complete
        # outer corners of the black border: the bitmap's cell 1 of 10 (20 px cells)
        want = np.array([[80, 40], [240, 40], [240, 200], [80, 200]]) - 0.5
        assert np.abs(det[0].corners - want).max() < 0.1


@pytest.mark.parametrize('tilt', [60.0, 70.0, 75.0])
def test_strongly_foreshortened_tag_is_found(tilt):
    """
    A tag turned 70° (and 75°) from the camera is decoded, corners within 0.25 px.

    About the diagonal it is a thin rhombus whose four sides are long: the
    edge search's cell is its extent across each edge (before issue 30 the
    side's length: 2 px off at 75°).
    """
    board = TagBoard.single('apriltag_36h11', 5, 0.2)
    for axis in ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.7071, 0.7071, 0.0]):
        cTo = pose_from_tu([0.01, -0.01, 0.7], np.radians(tilt) * np.asarray(axis))
        img, gt = _render('perspective', board, cTo, supersample=8)
        assert gt.visible.all()
        det = TagDetector().detect(img)
        assert [d.id for d in det] == [5], axis
        assert np.abs(det[0].corners - gt.uv).max() < 0.25, (axis, det[0].corners - gt.uv)


def test_apriltag3_backend_is_optional(monkeypatch):
    """Without pupil-apriltags the apriltag3 backend says how to install it; bad names fail."""
    import sys
    monkeypatch.setitem(sys.modules, 'pupil_apriltags', None)      # import fails
    with pytest.raises(ImportError, match='pip install pupil-apriltags'):
        TagDetector(backend='apriltag3')
    TagDetector()                                                  # aruco needs nothing
    with pytest.raises(ValueError, match='backend'):
        TagDetector(backend='zbar')
    with pytest.raises(ValueError, match='4x4_50'):
        TagDetector('4x4_50', backend='apriltag3')
    with pytest.raises(ValueError, match='threads'):
        TagDetector(threads=0)


def test_apriltag3_backend_corners_on_renders():
    """Corners of AprilTag 3, reordered and shifted to the project's convention, refined."""
    pytest.importorskip('pupil_apriltags')
    board = TagBoard.single('apriltag_36h11', 3, 0.2)
    for rz in (0.0, 0.7, 2.0, -2.5):
        cTo = pose_from_tu([0.013, -0.021, 0.8], [0.25, -0.15, rz])
        img, gt = _render('perspective', board, cTo, supersample=8)
        for refine, tol in (('edges', 0.08), ('none', 0.3)):
            det = TagDetector(backend='apriltag3', refine=refine).detect(img)
            assert [d.id for d in det] == [3]
            assert np.abs(det[0].corners - gt.uv).max() < tol, (rz, refine)


#: corners nearer than this to the image's edge (px) leave the tag's outline cut
EDGE_PX = 3.0


@pytest.mark.parametrize('cam_name', sorted(CAMERAS))
@settings(max_examples=6, deadline=None, phases=(Phase.explicit, Phase.reuse, Phase.generate))
@given(tx=st.floats(-0.08, 0.08), ty=st.floats(-0.06, 0.06), z=st.floats(0.5, 0.8),
       rx=st.floats(-0.5, 0.5), ry=st.floats(-0.5, 0.5), rz=st.floats(-np.pi, np.pi))
def test_corners_through_every_camera_model(cam_name, tx, ty, z, rx, ry, rz):
    """Detection on the distorted image, edges fitted as great circles through the model."""
    board = TagBoard.single('apriltag_36h11', 11, 0.2)
    cam = CAMERAS[cam_name]
    cTo = pose_from_tu([tx, ty, z], [rx, ry, rz])
    img, gt = _render(cam_name, board, cTo, supersample=4)
    det = TagDetector(camera=cam).detect(img)
    h, w = img.shape[:2]
    inside = ((gt.uv >= EDGE_PX) & (gt.uv <= np.array([w - 1, h - 1]) - EDGE_PX)).all()
    if not (gt.visible.all() and inside):
        # a corner outside the image, or so close to its edge that the black square's
        # outline is cut (a corner 0.85 px from the top, found by hypothesis): a detector
        # needs the quad's outline whole; the tag may or may not decode
        return
    assert [d.id for d in det] == [11]
    assert np.abs(det[0].corners - gt.uv).max() < 0.25


def test_a_tag_touching_the_image_edge_is_skipped_by_the_property_above():
    """Return nothing; the pose hypothesis found: corner 0 at v = 0.85 px, the outline cut."""
    board = TagBoard.single('apriltag_36h11', 11, 0.2)
    cTo = pose_from_tu([0.0, -0.053172759794884956, 0.614891408243905],
                       [0.1727534758036141, -0.49221607637172937, 0.2])
    img, gt = _render('perspective', board, cTo, supersample=4)
    assert gt.visible.all() and gt.uv[:, 1].min() < EDGE_PX      # visible, but at the edge
    # 3 mm lower (its top corner 3.1 px inside the image), the same tag decodes
    cTo = pose_from_tu([0.0, -0.05, 0.614891408243905],
                       [0.1727534758036141, -0.49221607637172937, 0.2])
    img, gt = _render('perspective', board, cTo, supersample=4)
    assert gt.uv[:, 1].min() >= EDGE_PX
    assert [d.id for d in TagDetector(camera=CAMERAS['perspective']).detect(img)] == [11]
