"""
Tags in real photographs (test/data/tags, MANIFEST.md) against independent reference corners.

References (none is the code under test): ViSP's AprilTag detections shipped
with its images (AprilTag's own corners: order 1, 0, 3, 2 of OpenCV's and
pixel corners at integers, so −½ px; ``AprilTag.png``'s file is (row,
column)), and for the OpenCV tutorial photo ``cv2.cornerSubPix`` corners
checked by eye on zoomed crops (``make_reference.py``).
"""

from pathlib import Path
import re

import cv2
import numpy as np
import pytest

from vs_ros.core.kinds.tags.extraction import REPEATED_QUALITY, TagExtractionStage
from vs_ros.core.vision.tags import dictionary, TagDetector

DATA = Path(__file__).resolve().parents[2] / 'data' / 'tags'
#: photo, dictionary, reference file, reference convention
PHOTOS = [
    ('AprilTag.png', 'apriltag_36h11', 'AprilTag_ground_truth_detection.txt', 'visp_ij'),
    ('singlemarkersoriginal.jpg', '6x6_250', 'singlemarkersoriginal_corners.txt', 'project'),
    ('tag36_11_640x480.png', 'apriltag_36h11', 'corners_tag36_11.txt', 'visp_uv'),
    ('tag25_09_640x480.png', 'apriltag_25h9', 'corners_tag25_09.txt', 'visp_uv'),
    ('tag16_05_640x480.png', 'apriltag_16h5', 'corners_tag16_05.txt', 'visp_uv'),
]
REAL = PHOTOS[:2]          # the ViSP benchmark images are renders


def reference(name: str, convention: str) -> dict[int, np.ndarray]:
    """Return ``{id: corners (4, 2)}`` in OpenCV order and the project's pixel convention."""
    out: dict[int, list] = {}
    cur = None
    for line in (DATA / name).read_text().splitlines():
        t = line.split()
        if len(t) == 1:
            cur = int(re.findall(r'\d+', t[0])[-1])
            out[cur] = []
        elif len(t) == 2:
            out[cur].append([float(t[0]), float(t[1])])
    ref = {}
    for i, c in out.items():
        c = np.asarray(c)
        if convention.startswith('visp'):
            c = (c[:, ::-1] if convention == 'visp_ij' else c)[[1, 0, 3, 2]] - 0.5
        ref[i] = c
    return ref


def gray(name: str) -> np.ndarray:
    """Return the photo as grey uint8."""
    g = cv2.imread(str(DATA / name), cv2.IMREAD_GRAYSCALE)
    assert g is not None, name
    return g


def match(det, ref):
    """Return the reference ids found, and the corner errors (px, Euclidean) of the found."""
    found, errs = set(), []
    for d in det:
        r = ref.get(d.id)
        if r is not None and np.linalg.norm(d.corners - r, axis=1).max() < 5.0:
            found.add(d.id)
            errs.append(np.linalg.norm(d.corners - r, axis=1))
    return found, np.concatenate(errs) if errs else np.zeros(0)


@pytest.mark.parametrize('photo, dic, ref, conv', PHOTOS)
def test_every_reference_tag_found_within_a_pixel(photo, dic, ref, conv):
    """>= 95 % of the tags a human accepts (here all), every corner within 1 px."""
    r = reference(ref, conv)
    det = TagDetector(dic).detect(gray(photo))
    found, err = match(det, r)
    assert len(found) >= 0.95 * len(r) and len(found) == len(r), sorted(set(r) - found)
    assert err.max() < 1.0, err.max()
    # and the median well below: the real photo's worst corner is 0.35 px (docs/TAGS.md)
    assert np.median(err) < 0.3


@pytest.mark.parametrize('photo, dic, ref, conv', PHOTOS)
def test_never_fewer_than_plain_opencv(photo, dic, ref, conv):
    """Every tag OpenCV's ArucoDetector finds with its default settings is reported."""
    g = gray(photo)
    corners, ids, _ = cv2.aruco.ArucoDetector(
        dictionary(dic), cv2.aruco.DetectorParameters()).detectMarkers(g)
    det = TagDetector(dic).detect(g)
    for c, i in zip(corners, ids.ravel()):
        centre = np.asarray(c).reshape(4, 2).mean(axis=0)
        assert any(d.id == i and np.linalg.norm(d.corners.mean(axis=0) - centre) < 3.0
                   for d in det), (photo, int(i))
    assert len(det) >= len(ids)


def test_repeated_ids_in_a_real_photo():
    """The photo twice side by side: 24 tags, every id reported twice, flagged, by position."""
    g = gray('AprilTag.png')
    two = np.hstack([g, g])
    det = TagDetector().detect(two)
    assert len(det) == 24
    assert all(d.count == 2 and d.repeated for d in det)
    ids = [d.id for d in det]
    assert ids == sorted(ids) and set(ids) == set(range(8, 20))
    r = reference('AprilTag_ground_truth_detection.txt', 'visp_ij')
    for d in det:                     # each copy at its place, to the reference's accuracy
        shift = 0.0 if d.corners[:, 0].mean() < g.shape[1] else g.shape[1]
        assert np.abs(d.corners - r[d.id] - [shift, 0.0]).max() < 1.0


def test_a_target_with_a_repeated_id_picks_the_largest_and_says_so():
    """The extraction stage keeps the largest copy, deterministically, with a reduced quality."""
    g = gray('AprilTag.png')
    small = cv2.resize(g, None, fx=0.75, fy=0.75, interpolation=cv2.INTER_AREA)
    canvas = np.full((480, 640 + 480), 180, np.uint8)
    canvas[:, :640] = g
    canvas[:small.shape[0], 640:640 + small.shape[1]] = small
    stage = TagExtractionStage('apriltag_36h11', [8, 9])
    for img in (canvas, canvas[:, ::1].copy()):            # the same pick every time
        m = stage.process(img)
        uv, valid = m.points(8)
        assert valid.all()
        assert (uv[:, 0] < 640).all()                     # the full-size copies (left)
        assert np.allclose(m.quality, REPEATED_QUALITY)
        assert stage.status[8].startswith('repeated: 2 tags of id 8')
        assert 'largest' in stage.status[9]
    m = stage.process(g)
    assert np.allclose(m.quality, 1.0) and stage.status == {8: 'ok', 9: 'ok'}
    m = stage.process(np.full((480, 640), 200, np.uint8))
    assert not m.valid and stage.status == {8: 'missing', 9: 'missing'}


def test_a_real_tag_warped_to_70_degrees():
    """
    A real tag of the photo, re-imaged as if turned 70° (a homography), is found.

    The reference corners go through the same homography; the warp
    (bicubic) blurs the photo's pixels, hence 0.5 px.
    """
    g = gray('singlemarkersoriginal.jpg')
    r = reference('singlemarkersoriginal_corners.txt', 'project')[40]
    # the tag's plane turned 70° about its vertical axis, 4 tag widths away, imaged twice
    # as large: (x, y) in tag widths → (x cos θ, y, 4 + x sin θ), projected with f = 4
    w = np.linalg.norm(r[1] - r[0])
    centre = r.mean(axis=0)
    theta, dist, zoom = np.radians(70.0), 4.0, 2.0
    x, y = ((r - centre) / w).T
    z = dist + x * np.sin(theta)
    dst = np.column_stack([x * np.cos(theta), y]) * (dist / z)[:, None] * zoom * w + centre
    H = cv2.getPerspectiveTransform(r.astype(np.float32), dst.astype(np.float32))
    warped = cv2.warpPerspective(g, H, (g.shape[1], g.shape[0]), flags=cv2.INTER_CUBIC,
                                 borderMode=cv2.BORDER_REPLICATE)
    span = dst[:, 0].max() - dst[:, 0].min()
    assert span < 0.4 * zoom * w              # foreshortened: ~cos 70° of its width
    det = [d for d in TagDetector('6x6_250').detect(warped) if d.id == 40]
    assert len(det) == 1
    assert np.linalg.norm(det[0].corners - dst, axis=1).max() < 0.5


def test_apriltag3_backend_on_the_real_photos():
    """The optional AprilTag 3 backend finds the same tags, corners within 1 px too."""
    pytest.importorskip('pupil_apriltags')
    for photo, dic, ref, conv in PHOTOS:
        if not dic.startswith('apriltag'):
            continue
        r = reference(ref, conv)
        found, err = match(TagDetector(dic, backend='apriltag3').detect(gray(photo)), r)
        assert found == set(r) and err.max() < 1.0, photo
