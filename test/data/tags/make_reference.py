"""
Write singlemarkersoriginal_corners.txt: the reference corners of the OpenCV tutorial photo.

Made once, by hand-checked OpenCV primitives that are not the code under test:
``cv2.aruco`` with its default settings and no corner refinement gives the
ids and the integer-ish outline corners; each corner is then refined by
``cv2.cornerSubPix`` (window 3×3, the saddle of the grey-level gradients —
not an edge fit) on the grey image.  A human then looked at every corner on
8× zoomed crops (marks drawn) and accepted all 24 (MANIFEST.md).
Run: ``python test/data/tags/make_reference.py`` (rewrites the file).
"""

import os

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def main() -> None:
    """Detect, refine, write ``id`` then four ``u v`` lines (OpenCV order, project pixels)."""
    g = cv2.imread(os.path.join(HERE, 'singlemarkersoriginal.jpg'), cv2.IMREAD_GRAYSCALE)
    d = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_6X6_250)
    corners, ids, _ = cv2.aruco.ArucoDetector(d, cv2.aruco.DetectorParameters()).detectMarkers(g)
    out = []
    for c, i in sorted(zip(corners, ids.ravel()), key=lambda ci: int(ci[1])):
        p = np.asarray(c, np.float32).reshape(-1, 1, 2).copy()
        cv2.cornerSubPix(g, p, (3, 3), (-1, -1),
                         (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 100, 1e-3))
        out.append(f'{int(i)}')
        out += [f'{u:.3f} {v:.3f}' for u, v in p.reshape(4, 2)]
    with open(os.path.join(HERE, 'singlemarkersoriginal_corners.txt'), 'w') as f:
        f.write('\n'.join(out) + '\n')


if __name__ == '__main__':
    main()
